# expect: exceeds the element budget
# Platygyra daedalea (Ellis & Solander, 1786), lesser valley (brain) coral: massive meandroid
# merulinid, common in most Indo-Pacific reef environments.
# Full references: docs/species-sources.md, section "Platygyra daedalea".
id: platygyra_daedalea
name: Platygyra daedalea
common_name: lesser valley coral (brain coral)
phylum: Cnidaria
taxon_class: Anthozoa
ecology:
  # Recorded from subtidal rocks to ~30 m in most reef environments (Veron 2000). Best growth
  # is placed on the mid fore-reef slope, where massive brain corals replace the wave-zone
  # species; niche 13 +/- 10 m.
  depth_min_m: 0.5
  depth_max_m: 30.0
  depth_preferred_m: 13.0
  depth_tolerance_m: 10.0
  # Moderately shade-tolerant massive coral: Ik ~200, Ic ~25 umol photons m-2 s-1 (lower range
  # for corals photoacclimated to slope light, Falkowski, Jokiel & Kinzie 1990; Anthony &
  # Hoegh-Guldberg 2003).
  light_saturation: 200.0
  light_compensation: 25.0
  # Massive domes are mechanically robust (Madin & Connolly 2006).
  shear_tolerance_pa: 90.0
  shear_exponent: 2.0
  # Massive merulinids extend ~5-10 mm/yr (Babcock 1991 for Platygyra; Coral Trait Database,
  # Madin et al. 2016); colonies a metre or more across, up to ~2 m (Veron 2000).
  growth_rate_m_per_year: 0.008
  max_radius_m: 1.0
  recruit_radius_m: 0.005
  min_radius_m: 0.003
  # Long-lived, low-mortality massive coral; size-dependent survival (Babcock 1991).
  lifespan_years: 100.0
  mortality_per_year: 0.01
  # Hermaphroditic broadcast spawner in the GBR mass spawning (Babcock et al. 1986), mature
  # after several years (Babcock 1991); larvae can settle within days, so many recruit locally
  # (Miller & Mundy 2003). Counts and distances are model calibration.
  recruitment_rate_per_year: 3.0
  maturity_years: 6.0
  dispersal_m: 60.0
  larval_supply_per_ha_year: 8.0
  # Extracoelenteric digestion and sweeper tentacles put faviids/merulinids high in the
  # aggression hierarchy (Lang & Chornesky 1990).
  competitive_strength: 1.2
  layer: benthic
material:
  # Brown walls with grey or green valleys (Veron 2000).
  color: "#7f8f4e"
  roughness: 0.8
shape:
  grammar: massive
  height: 0.5
  lobes: "= integer(0, 1e12)"
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (bundled demo reef); ru = 14 tiles round a head.
  resolution: 512
  tile_m: 0.1
  girth_m: 1.378
  # Meandroid: long meandering valleys between low, often perforated walls; valleys wider
  # than in P. lamellina (Veron 2000). Wall-to-wall ~9 mm, ~3 mm deep (estimates from
  # photographs of the skeleton).
  valleys:
    wavelength_m: 0.009
    depth_m: 0.003
    crest: 1.4
  # "Usually with brown walls and grey or green valleys" (Veron 2000).
  albedo:
    tip_color: "#7a5a36"
    tip_mix: 0.75
    low: 0.75
