# How hot must the AX-9 of case U be at release to clear a powerline 150 m downwind,
# 15 m high, with a 2 m margin, in 11 kn? Frozen envelope temperature, no burner
# (the paper's assumptions): the least release temperature, verified by re-simulation.
#
# Run:  launchopt optimize problems/powerline_min_temperature.yaml --out out/powerline
name: AX-9, 11 kn, powerline 150 m downwind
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
  - {name: powerline, distance: 150 m, width: 0 m, height: 15 m}
optimize:
  task: min_launch_temperature
  horizon: auto                  # until the powerline is passed (tail 0 s), at most max_horizon (600 s)
  tail: 0 s
  intervals: 60                  # per 60 s of flight with horizon auto
  clearance_margin: 2 m
  max_envelope_temperature: 120 degC
simulation:
  duration: 60 s
  step: 0.1 s
