# Sarcophyton glaucum (Quoy & Gaimard, 1833), toadstool leather coral: an alcyoniid soft
# coral whose smooth stalk carries a broad, folded cap (capitulum) covered with polyps.
# Full references: docs/species-sources.md, section "Sarcophyton glaucum".
id: sarcophyton_glaucum
name: Sarcophyton glaucum
common_name: toadstool leather coral
phylum: Cnidaria
taxon_class: Anthozoa
ecology:
  # Reef flats, lagoons and upper slopes to ~30 m, most common in the top 10 m
  # (Fabricius & Alderslade 2001): niche 8 +/- 9 m.
  depth_min_m: 1.0
  depth_max_m: 30.0
  depth_preferred_m: 8.0
  depth_tolerance_m: 9.0
  # Zooxanthellate: Ik ~200-300 for alcyoniids (Fabricius & Alderslade 2001; estimate).
  light_saturation: 250.0
  light_compensation: 30.0
  # Flexible, leathery tissue bends with surge instead of breaking (Fabricius & Alderslade
  # 2001), but whole colonies are torn off in the heaviest surf: off the crest on this scale.
  shear_tolerance_pa: 45.0
  shear_exponent: 2.0
  # Caps spread a few cm a year to ~1 m across (Fabricius & Alderslade 2001; estimate).
  growth_rate_m_per_year: 0.04
  max_radius_m: 0.5
  recruit_radius_m: 0.01
  min_radius_m: 0.005
  lifespan_years: 30.0
  mortality_per_year: 0.05
  # Gonochoric, one brief annual spawning (Benayahu & Loya 1986); counts and distances are
  # model calibration.
  recruitment_rate_per_year: 1.5
  maturity_years: 3.0
  dispersal_m: 20.0
  larval_supply_per_ha_year: 8.0
  # Terpenes harm neighbouring hard corals (Sammarco, Coll & La Barre 1985); a soft coral
  # still yields to the faster hard corals it meets.
  competitive_strength: 1.1
  layer: benthic
material:
  # Cream, tan or yellow-brown, the polyps often greenish (Fabricius & Alderslade 2001).
  color: "#c4b07a"
  roughness: 0.7
shape:
  grammar: leather
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (estimate from the cap's circumference).
  resolution: 256
  tile_m: 0.03
  girth_m: 0.6
  # Smooth leathery surface pocked by the openings of retracted polyps (~1 mm) between
  # the expanded ones (Fabricius & Alderslade 2001).
  ridges:
    size_m: 0.003
    height_m: 0.0003
    elongation: 1.5
  albedo:
    low: 0.85
tips:
  # Autozooids: short, eight-tentacled polyps standing out of the cap (Fabricius &
  # Alderslade 2001), shorter and plainer than Xenia's pinnate polyps.
  xenia_polyp:
    mesh: pinnate_polyp
    tentacles: 8
    stalk_length: 0.35
    stalk_radius: 0.08
    stalk_flare: 1.3
    tentacle_length: 0.35
    tentacle_radius: 0.025
    spread_deg: 60
    curl_deg: 30
    pinnules: 2
    pinnule_length: 0.05
    pinnule_angle_deg: 55
    irregularity: 0.2
