# expect: nested more than 100 levels
# Acropora cervicornis (Lamarck, 1816), staghorn coral: fast, fragile Caribbean branching coral
# that spreads mainly by fragmentation; colonies are short-lived but the genets persist.
# Full references: docs/species-sources.md, section "Acropora cervicornis".
id: acropora_cervicornis
name: Acropora cervicornis
common_name: staghorn coral
phylum: Cnidaria
taxon_class: Anthozoa
ecology:
  # 3-20 m on the fore reef, with thickets concentrated in the "cervicornis zone" at ~5-20 m
  # of Jamaican reefs (Goreau 1959): niche 11 +/- 8 m.
  depth_min_m: 3.0
  depth_max_m: 20.0
  depth_preferred_m: 11.0
  depth_tolerance_m: 8.0
  # Photosynthesis and calcification saturate at a few hundred umol photons m-2 s-1
  # (Chalker & Taylor 1978; Chalker 1981 P-I fits for this species).
  light_saturation: 300.0
  light_compensation: 50.0
  # Fragile: thin branches snap in storms and heavy surge (Tunnicliffe 1981; Madin &
  # Connolly 2006), so it is excluded from the breaking zone and the shallow fore reef.
  shear_tolerance_pa: 22.0
  shear_exponent: 2.0
  # Branch extension 10-20 cm/yr, among the fastest corals (Shinn 1966; Gladfelter et al. 1978).
  # Thickets of coalesced colonies a few metres across.
  growth_rate_m_per_year: 0.12
  max_radius_m: 1.5
  # Recruits are mostly branch fragments of a few cm (Tunnicliffe 1981), so larger than larvae.
  recruit_radius_m: 0.03
  min_radius_m: 0.01
  # Colonies break up within 1-2 decades; high yearly loss to storms, disease and predation
  # (Tunnicliffe 1981; Highsmith 1982).
  lifespan_years: 15.0
  mortality_per_year: 0.1
  # Fragmentation: many local "recruits" that land within a few metres of the parent; sexual
  # recruits are rare (Highsmith 1982; Tunnicliffe 1981). Counts are model calibration.
  recruitment_rate_per_year: 6.0
  maturity_years: 2.0
  dispersal_m: 2.0
  larval_supply_per_ha_year: 1.0
  # Fast-growing thickets overtop neighbours (Lang & Chornesky 1990).
  competitive_strength: 1.4
  layer: benthic
material:
  # Golden tan to brown with pale growing tips (Veron 2000).
  color: "#b98a4a"
  roughness: 0.7
shape:
  grammar: branching
  stems: "= 1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1+1"
  stem_length: "= 0.45 * radius"
  stem_radius: "= 0.05 * radius"
  shrink: 0.8
  angle: 45
  tilt: 40
  side: 0.5                    # open, sparsely branched antlers
skin:
  # Read by the bake stage (docs/skin.md). girth_m: area-weighted median of metres per unit
  # of u over the decoded representatives (bundled demo reef); ru = 5 tiles round a branch.
  resolution: 512
  tile_m: 0.04
  girth_m: 0.2
  # Radial corallites: tubular, cup-shaped, 2-3 mm across, protruding 2-3 mm, densely and
  # evenly spaced, opening obliquely towards the branch tip (Veron 1986, genus Acropora;
  # "tubular appressed with oblique openings").
  cups:
    spacing_m: 0.0035
    base: 0.42
    rim_m: 0.002
    pit_m: 0.0008
    pit: 0.45
    lean_deg: 50
    lean_jitter_deg: 12
  # Pale corallite lips on a golden-brown branch.
  albedo:
    tip_color: "#eadcb4"
    tip_mix: 0.5
    low: 0.6
tips:
  # Growing branch tips: a prominent tubular axial corallite whose cup holds two cycles
  # of septa (12), and tubular radial corallites leaning outwards; polyps extend mainly
  # at night, so retracted here (Wallace 1999; Veron 2000). The grammar places the tip at
  # the branch end with length 2.2 x its radius: base_radius 0.45 continues the branch.
  coral_polyp:
    mesh: corallite_tip
    base_radius: 0.45
    shaft_length: 0.3
    dome_height: 0.35
    axial_radius: 0.16
    axial_height: 0.35
    calice_depth: 0.12
    septa: 12
    radials: 6
    radial_radius: 0.07
    radial_length: 0.14
    radial_angle_deg: 50
    tentacles: 0
    irregularity: 0.15
