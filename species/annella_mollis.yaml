# Annella mollis (Nutting, 1910), giant sea fan: azooxanthellate subergorgiid gorgonian that
# spreads its fan across the current on deeper fore-reef slopes and walls (Indo-Pacific).
# Full references: docs/species-sources.md, section "Annella mollis".
id: annella_mollis
name: Annella mollis
common_name: giant sea fan
phylum: Cnidaria
taxon_class: Anthozoa
ecology:
  # Current-swept slopes and walls, mostly 10-40 m (Fabricius & Alderslade 2001):
  # niche 24 +/- 15 m.
  depth_min_m: 10.0
  depth_max_m: 40.0
  depth_preferred_m: 24.0
  depth_tolerance_m: 15.0
  # Azooxanthellate suspension feeder (Fabricius & Alderslade 2001): no light dependence.
  light_saturation: 1.0
  light_compensation: 0.0
  # Flexible but tall fans are torn off by surge; it needs current, not breaking waves
  # (Fabricius & Alderslade 2001). Moderate; the Pa value is an estimate.
  shear_tolerance_pa: 25.0
  shear_exponent: 2.0
  # Gorgonian fans grow a few cm a year (annual rings in gorgonians, Grigg 1974); fans reach
  # ~2 m across (Fabricius & Alderslade 2001).
  growth_rate_m_per_year: 0.03
  max_radius_m: 1.0
  recruit_radius_m: 0.01
  min_radius_m: 0.005
  # Slow-growing, probably a century or more for the largest fans (Grigg 1974 ages; estimate).
  lifespan_years: 100.0
  mortality_per_year: 0.02
  # Separate-sex colonies spawn into the current; planulae settle on hard substrate
  # (Fabricius & Alderslade 2001). Counts and distances are model calibration.
  recruitment_rate_per_year: 0.5
  maturity_years: 5.0
  dispersal_m: 30.0
  larval_supply_per_ha_year: 1.5
  # Flexible fans neither overgrow nor sting their neighbours (estimate).
  competitive_strength: 0.8
  layer: benthic
material:
  # Orange to pink-orange when lit (looks grey-brown at depth) (Fabricius & Alderslade 2001).
  color: "#e0703a"
  roughness: 0.6
shape:
  grammar: gorgonian
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (bundled demo reef); ru = 4 tiles round a branch.
  resolution: 256
  tile_m: 0.02
  girth_m: 0.087
  # Retractile polyps in low calyx mounds ~1 mm across, crowded on all sides of the net's
  # branches (Fabricius & Alderslade 2001; spacing an estimate).
  cups:
    spacing_m: 0.0015
    base: 0.45
    rim_m: 0.0004
    pit_m: 0.0003
    pit: 0.4
  albedo:
    tip_color: "#f2a070"
    tip_mix: 0.4
    low: 0.7
tips:
  # Twigs of the net: thin branchlets forking in the fan's plane, with polyps on low
  # mounds (Fabricius & Alderslade 2001). Branchlets are 1-3 mm thick (estimate).
  gorgonian_twig:
    mesh: forked_twig
    radius: 0.035
    forks: 2
    fork_angle_deg: 35
    shrink: 0.7
    taper: 0.8
    polyp_mounds: 6
    mound_radius: 0.025
    irregularity: 0.15
