# How hot must the AX-9 of case U be at release to clear rising terrain downwind in 11 kn? The
# field is flat for 40 m, then slopes up to a 6-m crest at 140 m, where a line of 10-m trees stands
# to 190 m; keep 2 m above it all. Heights are above the level of the launch point, linear between
# the given points; the balloon's ground stays the flat launch field. Frozen envelope temperature,
# no burner: the least release temperature, verified by re-simulation.
#
# Run:  launchopt optimize problems/terrain_ridge_min_temperature.yaml --out out/ridge
name: AX-9, 11 kn, a field rising to a tree-lined ridge
balloon:
  envelope_volume: 3000 m^3
  inert_mass: 800 kg
  envelope_diameter: 18 m
  lift_coefficient: 0.25
  drag_coefficient_lateral: 0.7
  drag_coefficient_vertical: 0.5
  virtual_mass_coefficient: 0.25
site:
  pressure: 950 hPa
  temperature: 20 degC
wind:
  speed: 11 kn
launch:
  envelope_temperature: 108 degC     # the starting guess for `simulate`; optimize chooses its own
obstacles:
  - {name: ridge, type: terrain, distances: [40 m, 140 m, 145 m, 190 m], heights: [0 m, 6 m, 16 m, 16 m]}
optimize:
  task: min_launch_temperature
  horizon: auto                  # until the last point (190 m) is passed, at most max_horizon (600 s)
  tail: 0 s
  intervals: 60                  # per 60 s of flight with horizon auto
  clearance_margin: 2 m
  max_envelope_temperature: 120 degC
