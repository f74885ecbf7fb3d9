# Turbinaria reniformis Bernard, 1896, yellow scroll coral: a foliose dendrophylliid whose
# thin, kidney-shaped plates rise in whorls and tiers, common in lagoons and on turbid
# fore reefs of the Indo-Pacific.
# Full references: docs/species-sources.md, section "Turbinaria reniformis".
id: turbinaria_reniformis
name: Turbinaria reniformis
common_name: yellow scroll coral
phylum: Cnidaria
taxon_class: Anthozoa
ecology:
  # "Shallow reef environments, especially where turbid" to ~20 m (Veron 2000); most
  # abundant on lagoon patch reefs and mid-slopes: niche 10 +/- 8 m.
  depth_min_m: 2.0
  depth_max_m: 20.0
  depth_preferred_m: 10.0
  depth_tolerance_m: 8.0
  # Heterotrophy lets it live in turbid, dim water; photosynthesis saturates low
  # (Anthony & Fabricius 2000, Turbinaria mesenterina).
  light_saturation: 200.0
  light_compensation: 25.0
  # Thin foliose plates break in strong surge (Madin & Connolly 2006: plate and foliose
  # shapes are the most vulnerable): a sheltered-water coral on this scale.
  shear_tolerance_pa: 35.0
  shear_exponent: 2.0
  # Plate margins extend ~2 cm a year (Turbinaria spp. in the Coral Trait Database, Madin et
  # al. 2016); colonies over 2 m across.
  growth_rate_m_per_year: 0.02
  max_radius_m: 1.0
  recruit_radius_m: 0.008
  min_radius_m: 0.004
  lifespan_years: 50.0
  mortality_per_year: 0.03
  # Gonochoric broadcast spawner (Willis 1987); counts and distances are model calibration.
  recruitment_rate_per_year: 4.0
  maturity_years: 5.0
  dispersal_m: 40.0
  larval_supply_per_ha_year: 20.0
  # Plates shade the corals beneath (Stimson 1985, the same mechanism in table corals).
  competitive_strength: 1.2
  layer: benthic
material:
  # "Yellow-green, with a pale margin" (Veron 2000).
  color: "#b3a640"
  roughness: 0.75
shape:
  grammar: plating
  crust_height: 0.1
  plates: "= 3 + integer(0, 3)"
  plate_length: "= 0.7 * radius"
  plate_width: "= 0.75 * radius"
  thickness: "= 0.03 * radius"
  tilt: 40                      # plates rise steeply in a whorl
  cup: 0.6                      # and roll up at the rim into scrolls
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (estimate from the plate's perimeter).
  resolution: 512
  tile_m: 0.05
  girth_m: 0.8
  # Tubular corallites 1.5-2 mm across, widely spaced on the upper side of the plates
  # (Veron 2000).
  cups:
    spacing_m: 0.005
    pit_m: 0.0009
    base: 0.35
    pit: 0.6
    shade: 0.5
  albedo:
    tip_color: "#e2dc9a"
    tip_mix: 0.5
    low: 0.7
