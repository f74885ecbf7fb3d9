# Montipora capitata (Dana, 1846), rice coral: plating/encrusting acroporid, the dominant coral
# of wave-swept Hawaiian reef flats and shallow fore reefs.
# Full references: docs/species-sources.md, section "Montipora capitata".
id: montipora_capitata
name: Montipora capitata
common_name: rice coral
phylum: Cnidaria
taxon_class: Anthozoa
ecology:
  # Recorded range reef flat to ~30 m, most abundant in the top 10 m (Veron 2000; Jokiel et
  # al. 2004). Best growth on the reef flat, where it dominates the wave-exposed shallow beds
  # (Dollar 1982; Storlazzi et al. 2005); net growth stops ~5 m either side of it (the depth
  # niche is parabolic: 1 at depth_preferred_m, 0 at +/- depth_tolerance_m), so it gives way
  # to Porites lobata and Pocillopora below ~6 m.
  depth_min_m: 0.3
  depth_max_m: 30.0
  depth_preferred_m: 1.0
  depth_tolerance_m: 5.0
  # Shallow, light-adapted zooxanthellae: Ik ~300-400, Ic ~40 umol photons m-2 s-1, the range
  # for shallow reef corals (Chalker 1981; Falkowski, Jokiel & Kinzie 1990).
  light_saturation: 350.0
  light_compensation: 40.0
  # The highest of the corals. Low encrusting plates are the forms that survive the breaking
  # zone on exposed Hawaiian reefs (Dollar 1982; Storlazzi et al. 2005 wave-breakage model;
  # Franklin et al. 2013). The Pa value is set against this model's peak bed shear stress
  # (~50 Pa at 2-3 m), so it keeps ~90% growth there.
  shear_tolerance_pa: 150.0
  shear_exponent: 2.0
  # Radial extension of plate margins of a few cm a year (Montipora spp. in the Coral Trait
  # Database, Madin et al. 2016); colonies reach ~3 m across (Veron 2000).
  growth_rate_m_per_year: 0.025
  max_radius_m: 1.5
  recruit_radius_m: 0.01
  min_radius_m: 0.005
  # Colonies persist for decades; background loss to storms, disease and predation
  # (Coles & Brown 2007, 25-year photo plots on Oahu).
  lifespan_years: 60.0
  mortality_per_year: 0.03
  # Hermaphroditic broadcast spawner (summer spawning; Padilla-Gamino & Gates 2012), mature
  # at a few years; fragments add local recruits (Highsmith 1982). Recruit counts, dispersal
  # and larval supply are model calibration (local retention plus outside supply).
  recruitment_rate_per_year: 2.0
  maturity_years: 3.0
  dispersal_m: 40.0
  larval_supply_per_ha_year: 6.0
  # Plates overtop and shade neighbours (Lang & Chornesky 1990).
  competitive_strength: 1.3
  layer: benthic
material:
  # Brown to red-brown, sometimes orange or purple, with pale verrucae (Veron 2000).
  color: "#7a4a2b"
  roughness: 0.75
shape:
  grammar: plating
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (bundled demo reef); ru = 17 tiles round a plate.
  resolution: 1024
  tile_m: 0.05
  girth_m: 0.827
  # Irregularly spaced verrucae, fused towards branch tips and plate margins (Veron 2000);
  # papillae of the genus are ~2-3 mm high and ~2 mm thick (Vaughan 1907, M. verrucosa).
  tubercles:
    spacing_m: 0.003
    height_m: 0.0015
    height_jitter: 0.35
    base: 0.4
    roundness: 1.5
  # Tiny immersed corallites, well under 1 mm across, in the coenosteum (Veron 2000).
  cups:
    spacing_m: 0.0011
    pit_m: 0.0004
    base: 0.3
    pit: 0.7
    shade: 0.6
  # "Usually pale brown with white verrucae" (Veron 2000).
  albedo:
    tip_color: "#ece2d2"
    tip_mix: 0.7
    low: 0.7
