# Chromis viridis (Cuvier, 1830), blue-green chromis: a small planktivorous damselfish that
# lives in schools over thickets of branching Acropora, diving into the branches when
# threatened.
# Full references: docs/species-sources.md, section "Chromis viridis".
id: chromis_viridis
name: Chromis viridis
common_name: blue-green chromis
phylum: Chordata
taxon_class: Actinopterygii
ecology:
  # Lagoons and sheltered reef flats to ~20 m (Randall 2005; Allen 1991): niche 5 +/- 8 m.
  depth_min_m: 1.0
  depth_max_m: 20.0
  depth_preferred_m: 5.0
  depth_tolerance_m: 8.0
  # A fish: light does not limit it (L = 1 wherever it lives, as for the anemonefish).
  light_saturation: 1.0
  light_compensation: 0.0
  # Shelters in the branches from surge; scarce on the wave-swept crest (Randall 2005).
  shear_tolerance_pa: 60.0
  shear_exponent: 2.0
  # Up to ~10 cm total length (Randall 2005), reached within a few years: radius = half the
  # length (a step's growth must stay below the largest radius).
  growth_rate_m_per_year: 0.035
  max_radius_m: 0.045
  recruit_radius_m: 0.006
  min_radius_m: 0.003
  # Short-lived, heavily preyed upon planktivore: a few years (Booth 1995, damselfish
  # demography).
  lifespan_years: 5.0
  mortality_per_year: 0.4
  # Demersal eggs, a pelagic larval phase of ~3-4 weeks; recruits settle onto branching
  # corals, often where others of their kind live (Booth 1992). Counts are model calibration.
  recruitment_rate_per_year: 2.0
  maturity_years: 1.0
  dispersal_m: 100.0
  larval_supply_per_ha_year: 150.0
  competitive_strength: 1.0
  layer: mobile
  # Each school keeps to one coral head (Booth 1992: groups of tens per colony).
  host: acropora_cervicornis
  host_distance_m: 0.4
  host_capacity: 12
material:
  # Iridescent pale blue-green (Randall 2005).
  color: "#74c8c0"
  roughness: 0.35
shape:
  grammar: fish
  depth: "= 0.42 * uniform(0.9, 1.1)"   # deep-bodied, laterally compressed damselfish
  width: "= 0.3 * uniform(0.9, 1.1)"
skin:
  # Read by the bake stage (docs/skin.md): the anemonefish's tiling, a fish of the same
  # build and size; cycloid scales ~1 mm.
  resolution: 256
  tile_m: 0.017
  girth_m: 0.068
  scales:
    size_m: 0.0013
    height_m: 0.0001
    free_edge: "-v"
  albedo:
    tip_color: "#d8f4ff"
    tip_mix: 0.3
    low: 0.85
