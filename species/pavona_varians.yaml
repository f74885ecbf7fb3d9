# Pavona varians Verrill, 1864: an encrusting to submassive agariciid of Indo-Pacific reefs,
# its surface thrown into short irregular ridges (collines) between rows of shallow cups.
# Full references: docs/species-sources.md, section "Pavona varians".
id: pavona_varians
name: Pavona varians
common_name: encrusting cactus coral
phylum: Cnidaria
taxon_class: Anthozoa
ecology:
  # "Most reef environments", common from the reef flat to ~30 m (Veron 2000): niche
  # 8 +/- 9 m, shallower than the deep fans and sponges.
  depth_min_m: 1.0
  depth_max_m: 30.0
  depth_preferred_m: 8.0
  depth_tolerance_m: 9.0
  # Agariciids are shade-tolerant among zooxanthellate corals: Ik ~200-300 (Falkowski,
  # Jokiel & Kinzie 1990).
  light_saturation: 250.0
  light_compensation: 30.0
  # Encrusting sheets hug the rock and are hard to break (Madin & Connolly 2006), though
  # less than the plates of the surf zone.
  shear_tolerance_pa: 100.0
  shear_exponent: 2.0
  # Encrusting margins advance slowly, ~1 cm a year (Pavona spp. in the Coral Trait Database,
  # Madin et al. 2016); sheets reach about a metre across.
  growth_rate_m_per_year: 0.01
  max_radius_m: 0.6
  recruit_radius_m: 0.005
  min_radius_m: 0.003
  # Long-lived, low background mortality (Madin et al. 2016).
  lifespan_years: 60.0
  mortality_per_year: 0.02
  # Brooder and spawner populations are both recorded (Glynn et al. 2000); counts and
  # distances are model calibration.
  recruitment_rate_per_year: 3.0
  maturity_years: 4.0
  dispersal_m: 30.0
  larval_supply_per_ha_year: 25.0
  # Weak competitor: overgrown by faster neighbours (Lang & Chornesky 1990).
  competitive_strength: 0.8
  layer: benthic
material:
  # Pale brown, green or yellow, often with paler ridges (Veron 2000).
  color: "#8c8350"
  roughness: 0.8
shape:
  grammar: massive
  height: 0.18                  # an encrusting sheet, thickening to low knobs
  lobes: "= integer(0, 2) + floor(2 * vigor)"
  lobe_size: 0.3
  lobe_height: 0.5
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (estimate from the sheet's circumference).
  resolution: 512
  tile_m: 0.06
  girth_m: 0.9
  # Short irregular collines ~3-5 mm apart with shallow corallites between them
  # (Veron 2000).
  valleys:
    wavelength_m: 0.004
    depth_m: 0.0012
    crest: 1.2
  albedo:
    tip_color: "#c8c090"
    tip_mix: 0.5
    low: 0.75
