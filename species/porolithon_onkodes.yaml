# Porolithon onkodes (Heydrich) Foslie 1909 (long known as Hydrolithon onkodes), the dominant
# crustose coralline alga of Indo-Pacific reef crests: a hard, pink, calcified crust that
# cements the reef framework and builds the algal ridge where the surf breaks.
# Full references: docs/species-sources.md, section "Porolithon onkodes".
id: porolithon_onkodes
name: Porolithon onkodes
common_name: crustose coralline alga
phylum: Rhodophyta
taxon_class: Florideophyceae
ecology:
  # Reef crest and flat to the upper fore reef, most abundant in the top few metres, sparse
  # below ~20 m (Littler & Doty 1975; Steneck 1997; Dean et al. 2015).
  depth_min_m: 0.0
  depth_max_m: 30.0
  depth_preferred_m: 3.0
  depth_tolerance_m: 25.0
  # Coralline crusts are shade-tolerant: Ik ~100-250, Ic ~5-15 umol photons m-2 s-1
  # (Littler & Doty 1975; Payri et al. 2001).
  light_saturation: 200.0
  light_compensation: 10.0
  # Thrives in the heaviest surf, where it builds algal ridges (Littler & Doty 1975): the
  # most wave-tolerant of the bundled species on this scale.
  shear_tolerance_pa: 400.0
  shear_exponent: 2.0
  # Marginal extension of a few mm a month on crests (Steneck & Adey 1976; Dean et al. 2015):
  # ~2 cm a year; crusts fuse into patches a metre and more across.
  growth_rate_m_per_year: 0.03
  max_radius_m: 1.0
  recruit_radius_m: 0.01
  min_radius_m: 0.005
  # Long-lived crusts that slough their surface instead of dying; lost to overgrowth and
  # bioerosion (Steneck 1997).
  lifespan_years: 40.0
  mortality_per_year: 0.04
  # Spores from conceptacles settle within metres; a steady rain of spores from the reef
  # around (model calibration).
  recruitment_rate_per_year: 1.0
  maturity_years: 1.0
  dispersal_m: 5.0
  larval_supply_per_ha_year: 40.0
  # Crusts resist turf where grazing and surf keep the turf short (Steneck 1997).
  competitive_strength: 1.3
  layer: substrate
material:
  # Pink to lilac, chalky (Littler & Littler 2003).
  color: "#c4879a"
  roughness: 0.9
  variation:
    hue_deg: 8
    saturation: 0.15
    value: 0.12
shape:
  grammar: massive
  height: 0.05                  # a crust a few cm thick, smoothing the rock's relief
  lobes: "= integer(0, 2)"      # crests of crust over the rock's knobs
  lobe_size: 0.25
  lobe_height: 0.35
  segments: 12
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (estimate from the dome's circumference).
  resolution: 256
  tile_m: 0.05
  girth_m: 1.2
  # A smooth chalky crust with low warty protuberances and scattered conceptacles, each
  # under 1 mm (Littler & Littler 2003).
  bumps:
    size_m: 0.01
    height_m: 0.0015
    shade: 0.35
  albedo:
    tip_color: "#e8c8d2"
    tip_mix: 0.3
    low: 0.8
