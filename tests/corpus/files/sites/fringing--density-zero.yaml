# expect: water.density_kg_m3: must be >=
# A windward fringing reef with trade-wind swell, in the spirit of the Hawaiian reefs where
# Montipora capitata, Pocillopora meandrina and Porites lobata dominate (Storlazzi et al. 2002).
name: fringing reef
waves:
  height_m: 1.5        # offshore significant height; trade-wind swell on Hawaiian fore reefs 1-2 m
  period_s: 10.0       # 8-12 s trade-wind swell
  direction_deg: 0     # from the north edge of the map (the ocean side of the presets)
  breaking_index: 0.78 # McCowan's depth-limited breaking criterion
  shoaling: true
  sheltering: true
  recovery_m: 300.0
bed:
  roughness_m: 0.1     # hydraulic roughness of reef framework, 0.05-0.2 m (Lowe et al. 2005)
water:
  attenuation_per_m: 0.08   # clear oceanic reef water, Kd(PAR) 0.05-0.1 per m
  surface_irradiance: 1500  # midday PAR just below the surface, umol photons/m2/s
  density_kg_m3: 0
terrain:
  pixel_size_m: null   # metres per pixel for depth maps whose EXR header does not say
simulation:
  step_years: 1.0
  overlap_allowed: 0.1
  inhibition: 1.0
  vigor_memory: 0.8
