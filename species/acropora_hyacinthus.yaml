# Acropora hyacinthus (Dana, 1846), table coral: broad, thin horizontal tables of fused
# branchlets on a short central foot, the signature growth form of Indo-Pacific reef crests
# and upper slopes.
# Full references: docs/species-sources.md, section "Acropora hyacinthus".
id: acropora_hyacinthus
name: Acropora hyacinthus
common_name: table coral
phylum: Cnidaria
taxon_class: Anthozoa
ecology:
  # Upper reef slopes and crests exposed to moderate waves, to ~25 m, most abundant at
  # 2-10 m (Veron 2000; Wallace 1999): niche 5 +/- 6 m.
  depth_min_m: 1.0
  depth_max_m: 25.0
  depth_preferred_m: 5.0
  depth_tolerance_m: 6.0
  # Shallow, light-adapted acroporid: Ik ~350-400 (Chalker 1981; Falkowski, Jokiel & Kinzie
  # 1990).
  light_saturation: 380.0
  light_compensation: 40.0
  # Tables are the coral shape most prone to dislodgement by waves as they grow (Madin &
  # Connolly 2006): kept off the breaking zone on this scale.
  shear_tolerance_pa: 55.0
  shear_exponent: 2.0
  # Fast radial extension, ~6-10 cm a year (Stimson 1985; A. hyacinthus in the Coral Trait
  # Database, Madin et al. 2016); tables to ~3 m across.
  growth_rate_m_per_year: 0.07
  max_radius_m: 1.5
  recruit_radius_m: 0.008
  min_radius_m: 0.004
  # Fast turnover: tables live for decades at most, lost to storms, bleaching and
  # crown-of-thorns (Madin et al. 2014, size-dependent mortality).
  lifespan_years: 35.0
  mortality_per_year: 0.06
  # Hermaphroditic broadcast spawner, mature at ~3-4 years (Wallace 1985; Baird & Marshall
  # 2002); counts and distances are model calibration.
  recruitment_rate_per_year: 5.0
  maturity_years: 4.0
  dispersal_m: 50.0
  larval_supply_per_ha_year: 20.0
  # Tables overtop and shade the corals beneath them (Stimson 1985).
  competitive_strength: 1.6
  layer: benthic
material:
  # Brown, cream or green, often with blue or pale growing margins (Veron 2000).
  color: "#9a8356"
  roughness: 0.7
shape:
  grammar: tabular
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (estimate from the table's plates).
  resolution: 1024
  tile_m: 0.04
  girth_m: 0.6
  # The table's upper surface bristles with short upright branchlets 5-10 mm apart,
  # each tipped with a tubular axial corallite (Wallace 1999): a dense array of cups.
  cups:
    spacing_m: 0.006
    base: 0.45
    rim_m: 0.002
    pit_m: 0.0008
    pit: 0.5
  albedo:
    tip_color: "#d8d6b8"
    tip_mix: 0.55
    low: 0.65
