# expect: exceeds the element budget
# Porites lobata Dana, 1846, lobe coral: massive, slow-growing, very long-lived reef builder of
# the Indo-Pacific, abundant from the reef flat down the fore reef.
# Full references: docs/species-sources.md, section "Porites lobata".
id: porites_lobata
name: Porites lobata
common_name: lobe coral
phylum: Cnidaria
taxon_class: Anthozoa
ecology:
  # Recorded from the reef flat to ~40 m, most abundant at 3-15 m on Hawaiian fore reefs
  # (Veron 2000; Dollar 1982; Jokiel et al. 2004): niche 7 +/- 7 m.
  depth_min_m: 0.5
  depth_max_m: 40.0
  depth_preferred_m: 7.0
  depth_tolerance_m: 7.0
  # Sun-loving shallow coral: Ik ~300-400, Ic ~40 umol photons m-2 s-1 (Falkowski, Jokiel &
  # Kinzie 1990; Chalker 1981).
  light_saturation: 350.0
  light_compensation: 40.0
  # Robust massive form, hard to break or dislodge (Storlazzi et al. 2005; Madin & Connolly
  # 2006 colony shape and dislodgement); second only to Montipora capitata here.
  shear_tolerance_pa: 120.0
  shear_exponent: 2.0
  # Radial extension ~1 cm/yr: 1.2 cm/yr in the main Hawaiian Islands (Grigg 1982), ~1.3
  # cm/yr for massive Porites on the GBR (Lough & Barnes 2000). Colonies several m across.
  growth_rate_m_per_year: 0.011
  max_radius_m: 4.0
  recruit_radius_m: 0.005
  min_radius_m: 0.003
  # Centuries-old colonies are common (annual density bands; Lough & Barnes 2000); very low
  # background mortality of large colonies.
  lifespan_years: 400.0
  mortality_per_year: 0.005
  # Gonochoric broadcast spawner with slow, episodic recruitment (recovery intervals of 15+
  # years, Coles & Brown 2007). Counts and distances are model calibration.
  recruitment_rate_per_year: 2.0
  maturity_years: 8.0
  dispersal_m: 60.0
  larval_supply_per_ha_year: 10.0
  # Low aggression but wins by sheer size and persistence (Lang & Chornesky 1990).
  competitive_strength: 1.0
  layer: benthic
material:
  # Cream, yellow-green or tan, sometimes blue or purple (Veron 2000).
  color: "#c2b84f"
  roughness: 0.8
shape:
  grammar: massive
  height: 0.6
  lobes: 1.0e10
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (bundled demo reef); ru = 75 tiles round a colony.
  resolution: 1024
  tile_m: 0.08
  girth_m: 6.018
  # Very small, closely packed cerioid corallites ~1-1.5 mm across joined by shared porous
  # walls, shallow, with a small central columella (Veron 2000; polyps ~1 mm).
  cells:
    spacing_m: 0.0012
    depth_m: 0.0005
    wall: 0.6
    columella_m: 0.00015
  # The uneven, hummocky surface of the lobes, centimetres across (estimate).
  bumps:
    size_m: 0.02
    height_m: 0.004
    shade: 0.4
  albedo:
    low: 0.7
