# Algal turf, the epilithic algal matrix: a multispecies mat of filamentous and small corticated
# algae (Polysiphonia, Sphacelaria, Gelidiella and cyanobacteria) a few millimetres tall, with
# trapped sediment and detritus. It covers most of the rock that colonies have not taken, and
# is the largest benthic category on many Indo-Pacific reefs. A functional group, not one
# species: one individual is a patch of turf.
# Full references: docs/species-sources.md, section "Algal turf".
id: algal_turf
name: Algal turf (epilithic algal matrix)
common_name: algal turf
phylum: Rhodophyta (mostly)
taxon_class: several (a functional group)
ecology:
  # On every hard substrate from the reef flat to beyond 30 m; densest and most productive
  # in the shallows (Klumpp & McKinnon 1989; Wilson et al. 2003): niche 3 +/- 25 m.
  depth_min_m: 0.2
  depth_max_m: 40.0
  depth_preferred_m: 3.0
  depth_tolerance_m: 25.0
  # Turf photosynthesis saturates near 200-300 umol photons m-2 s-1 and compensates below
  # 20 (Carpenter 1985, Klumpp & McKinnon 1989).
  light_saturation: 250.0
  light_compensation: 15.0
  # Short turfs persist on exposed flats, but in the surf zone crustose coralline algae take
  # the rock (Littler & Doty 1975; Steneck 1997): below Porolithon onkodes on this scale.
  shear_tolerance_pa: 90.0
  shear_exponent: 2.0
  # Turf colonises cleared rock within weeks and closes a gap within months (Diaz-Pulido &
  # McCook 2002): tens of cm a year of patch spread. A patch here stands for up to 2 m of mat.
  growth_rate_m_per_year: 0.15
  max_radius_m: 1.5
  recruit_radius_m: 0.05
  min_radius_m: 0.03
  # Cropped daily by parrotfish, surgeonfish and urchins, and cleared by storms and sand
  # scour; a patch is a short-lived unit (Carpenter 1986; Hughes et al. 2007).
  lifespan_years: 20.0
  mortality_per_year: 0.12
  # Spores, fragments and vegetative spread: settlement close by and a dense rain of
  # propagules from the reef around (model calibration).
  recruitment_rate_per_year: 3.0
  maturity_years: 1.0
  dispersal_m: 3.0
  larval_supply_per_ha_year: 250.0
  # Within the substrate layer turf overgrows crusts where grazing is light (Steneck 1997);
  # every benthic colony overgrows it (the layer rule, docs/model.md).
  competitive_strength: 1.0
  layer: substrate
material:
  # Olive to brown-green, dulled by trapped sediment (Wilson et al. 2003).
  color: "#6b6a3c"
  roughness: 0.95
  variation:
    hue_deg: 10
    saturation: 0.2
    value: 0.15
shape:
  grammar: massive
  height: 0.03                  # a mat a few cm thick at most, hugging the rock
  lobes: 0
  segments: 12
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (estimate from the dome's circumference).
  resolution: 256
  tile_m: 0.05
  girth_m: 1.5
  # Filaments a few mm tall in tufts, trapping sediment (Purcell 2000): a fine, even fuzz.
  bumps:
    size_m: 0.004
    height_m: 0.002
    shade: 0.5
  albedo:
    low: 0.7
