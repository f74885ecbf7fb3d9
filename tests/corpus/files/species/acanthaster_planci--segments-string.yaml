# expect: shape.segments: expected a number
# Acanthaster planci (Linnaeus, 1758), crown-of-thorns starfish: coral-eating sea star of the
# Indo-Pacific with enormous fecundity and outbreak dynamics.
# Full references: docs/species-sources.md, section "Acanthaster planci".
id: acanthaster_planci
name: Acanthaster planci
common_name: crown-of-thorns starfish
phylum: Echinodermata
taxon_class: Asteroidea
ecology:
  # Juveniles hide in shallow rubble and the boulder zone; adults move down to the reef slope
  # and feed mostly at 3-17 m (Zann et al. 1987; Moran 1986); recorded to ~40 m.
  # Niche 10 +/- 7 m.
  depth_min_m: 0.5
  depth_max_m: 40.0
  depth_preferred_m: 10.0
  depth_tolerance_m: 7.0
  # Corallivore: no light dependence.
  light_saturation: 1.0
  light_compensation: 0.0
  # Avoids strong surge; hides in crevices (Moran 1986); the Pa value is an estimate.
  shear_tolerance_pa: 40.0
  shear_exponent: 2.0
  # Diameter grows 2.6, 16.7 and 5.3 mm/month in the algal-feeding, early coral-feeding and
  # adult phases (Zann et al. 1987): ~0.1 m/yr of radius at its fastest. Adults 25-35 cm
  # across, rarely more (Moran 1986).
  growth_rate_m_per_year: 0.12
  max_radius_m: 0.25
  recruit_radius_m: 0.005
  min_radius_m: 0.003
  # Adults turn senile after ~5 years and rarely live beyond ~8 (Lucas 1984; Pratchett et al.
  # 2014); juvenile mortality is very high, ~99% between 8 and 23 months (Zann et al. 1987).
  lifespan_years: 8.0
  mortality_per_year: 0.25
  # Mature at ~2 years (Zann et al. 1987); up to tens of millions of eggs, larvae drift for
  # 9-42 days (Babcock & Mundy 1992; Pratchett et al. 2014). Non-outbreak densities are only
  # a few per hectare, so local recruitment and outside supply are kept small (calibration).
  recruitment_rate_per_year: 2.0
  maturity_years: 2.0
  dispersal_m: 300.0
  larval_supply_per_ha_year: 2.0
  # Neutral among the mobile grazers and predators (estimate).
  competitive_strength: 1.0
  layer: mobile
material:
  # Grey-purple to red-brown with reddish spines in the Pacific (Moran 1986).
  color: "#6e4a7e"
  roughness: 0.6
shape:
  grammar: asteroidea
  arms: "= integer(12, 19)"   # 12-19 arms (Moran 1988)
  disc: "= 0.42 * radius"     # a broad disc: about half the total radius
  flatness: 0.38
  arm_base: 0.16               # arms narrow next to the broad disc, so 19 still fit round it
  arm_tip: 0.05
  curl: 4
  segments: many
  joints: 1                    # short conical arms
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (the bundled demo reef); tile_m puts about five
  # spines across a tile and ru = 2 tiles around a typical arm.
  resolution: 512
  tile_m: 0.072
  girth_m: 0.144
  # Long, sharp, mildly venomous aboral spines, ~3 cm and up to ~5 cm long, on a meshwork of
  # ossicles (Moran 1997; Birkeland & Lucas 1990); they slant towards the arm tip (+v).
  spines:
    spacing_m: 0.015
    height_m: 0.025
    height_jitter: 0.3
    base: 0.3
    sharpness: 1.6
    lean_deg: 30
    lean_jitter_deg: 12
  # Small granules and pedicellariae on the skin between the spines.
  tubercles:
    spacing_m: 0.0025
    height_m: 0.0005
    shade: 0.3
  # Red-, orange- or yellow-tipped spines on a grey-purple body (Moran 1997).
  albedo:
    tip_color: "#d0593c"
    tip_mix: 0.8
    low: 0.6
