# Xestospongia testudinaria (Lamarck, 1815), giant barrel sponge: Indo-Pacific counterpart of
# the Caribbean X. muta; a large, long-lived heterotrophic filter feeder of the reef slope.
# Full references: docs/species-sources.md, section "Xestospongia testudinaria".
id: xestospongia_testudinaria
name: Xestospongia testudinaria
common_name: giant barrel sponge
phylum: Porifera
taxon_class: Demospongiae
ecology:
  # Recorded from ~5 to 40+ m, most abundant at 10-30 m on the fore-reef slope (McGrath et
  # al. 2018 for X. testudinaria; McMurray et al. 2008 for X. muta): niche 28 +/- 18 m.
  depth_min_m: 8.0
  depth_max_m: 45.0
  depth_preferred_m: 28.0
  depth_tolerance_m: 18.0
  # Heterotrophic filter feeder; X. muta growth does not differ between 15, 20 and 30 m
  # (McMurray et al. 2008): no light dependence.
  light_saturation: 1.0
  light_compensation: 0.0
  # Large barrels are dislodged or broken by storm surge (estimate).
  shear_tolerance_pa: 20.0
  shear_exponent: 2.0
  # Specific growth slows with size (von Bertalanffy fits, McMurray et al. 2008; McGrath et
  # al. 2018); ~1-2 cm/yr of radius is an estimate from their size-age curves. Barrels reach
  # ~1.5 m across.
  growth_rate_m_per_year: 0.015
  max_radius_m: 0.75
  recruit_radius_m: 0.005
  min_radius_m: 0.003
  # Large Indo-Pacific barrels are decades to centuries old (McGrath et al. 2018), less than
  # the millennia suggested for the largest X. muta (McMurray et al. 2008).
  lifespan_years: 150.0
  mortality_per_year: 0.015
  # Broadcast spawner with short-lived parenchymella larvae; recruitment is low and sporadic
  # (McMurray et al. 2008; McGrath et al. 2018). Counts and distances are model calibration.
  recruitment_rate_per_year: 0.4
  maturity_years: 8.0
  dispersal_m: 30.0
  larval_supply_per_ha_year: 1.0
  # Important spatial competitor on reef slopes (McMurray et al. 2008).
  competitive_strength: 1.3
  layer: benthic
material:
  # Maroon to pink-brown, pale inside the osculum.
  color: "#8c3b3b"
  roughness: 0.9
shape:
  grammar: sponge
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (bundled demo reef); ru = 8 tiles round a barrel.
  resolution: 512
  tile_m: 0.2
  girth_m: 1.647
  # Barrel sponges' outer walls are irregularly ridged and pitted, the ridges running up the
  # barrel, with a hard, rough, conulose surface between (Xestospongia; de Voogd et al.
  # 2006). Sizes are estimates from photographs.
  ridges:
    size_m: 0.04
    height_m: 0.012
    elongation: 3
    sharpness: 2
  bumps:
    size_m: 0.006
    height_m: 0.0015
    shade: 0.3
  albedo:
    low: 0.6
