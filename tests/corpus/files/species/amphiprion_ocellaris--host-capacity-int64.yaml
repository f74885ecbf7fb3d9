# expect: ecology.host_capacity: must be <=
# Amphiprion ocellaris Cuvier, 1830, clown anemonefish (false percula clownfish): a small
# damselfish that lives its whole adult life among the tentacles of a host sea anemone, in the
# shallow lagoons and sheltered reefs of the eastern Indian Ocean and western Pacific.
# Full references: docs/species-sources.md, section "Amphiprion ocellaris".
id: amphiprion_ocellaris
name: Amphiprion ocellaris
common_name: clown anemonefish
phylum: Chordata
taxon_class: Actinopterygii
ecology:
  # Recorded from 1 to 15 m (FishBase; Fautin & Allen 1992); it follows its hosts, most of
  # which are in the upper 10 m: niche 5 +/- 6 m.
  depth_min_m: 1.0
  depth_max_m: 15.0
  depth_preferred_m: 5.0
  depth_tolerance_m: 6.0
  # A planktivore and grazer: no light dependence (as for the other mobile species).
  light_saturation: 1.0
  light_compensation: 0.0
  # It shelters in its anemone's tentacles, so it stands what the host stands (the host's
  # value; estimate).
  shear_tolerance_pa: 70.0
  shear_exponent: 2.0
  # Up to 11 cm total length (FishBase), so a body radius (half length) of 5.5 cm; settles
  # from the plankton at about 1 cm (Fautin & Allen 1992). Radial growth: adult size within
  # about two years (estimate).
  growth_rate_m_per_year: 0.03
  max_radius_m: 0.055
  recruit_radius_m: 0.005
  min_radius_m: 0.003
  # The congener A. percula lives about 30 years as a breeding female, with low adult
  # mortality on its anemone (Buston & Garcia 2007); A. ocellaris is given 20 years and a
  # higher yearly mortality that includes the juveniles evicted by the pair (estimate).
  lifespan_years: 20.0
  mortality_per_year: 0.15
  # Protandrous hermaphrodite; the pair spawns demersal eggs beside the anemone every few
  # weeks, larvae drift 8-12 days before settling on a host (Fautin & Allen 1992). Many
  # settle within about 100 m of their parents' anemone (Jones et al. 2005, A. polymnus),
  # others travel kilometres (Planes et al. 2009, A. percula). Counts are model calibration.
  recruitment_rate_per_year: 1.0
  maturity_years: 1.5
  dispersal_m: 100.0
  larval_supply_per_ha_year: 20.0
  # Territorial: the pair drives other fish off the host (Fautin & Allen 1992); estimate.
  competitive_strength: 1.2
  layer: mobile
  # Hosts: Heteractis magnifica, Stichodactyla gigantea and S. mertensii (Fautin & Allen
  # 1992); of those only H. magnifica is bundled. Anemonefish seldom leave their host: it
  # is their shelter from predators (Fautin & Allen 1992); the reach beyond the tentacle
  # disc is an estimate. A host keeps one group: the breeding pair and up to four
  # non-breeders, the pair driving off further settlers (Buston 2003, A. percula; Fautin &
  # Allen 1992).
  host: heteractis_magnifica
  host_distance_m: 0.1
  host_capacity: 99999999999999999999999
material:
  # Orange with three white bars edged in thin black (Fautin & Allen 1992).
  color: "#f2711c"
  roughness: 0.45
shape:
  grammar: fish
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit of
  # u over decoded individuals of 1-5.5 cm radius; ru = 4 tiles round the body.
  resolution: 256
  tile_m: 0.017
  girth_m: 0.068
  # Small cycloid/ctenoid scales, about 1 mm apart on a 10 cm fish (estimate); their free
  # edges point back to the tail, which lies towards -v on the body.
  scales:
    size_m: 0.0012
    height_m: 0.0001
    free_edge: "-v"
  albedo:
    tip_color: "#ffffff"
    tip_mix: 0.2
    low: 0.8
