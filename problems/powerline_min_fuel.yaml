# The least propane after release to clear a 30-m powerline 150 m downwind with a 2 m
# margin, released at 110 degC in 11 kn: twin 3-MW burners at 80 % efficiency, a 1-s
# reaction delay, still-air loss 3 W/(m^2 K), never above 118 degC. The continuous optimum
# q(t) is turned into a pilot burn plan (whole burners, at least 2 s) and both are
# re-simulated.
#
# Run:  launchopt optimize problems/powerline_min_fuel.yaml --out out/min_fuel
name: AX-9, 11 kn, 30-m powerline 150 m downwind, least propane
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
  envelope_temperature: 110 degC
thermal:
  model: open_envelope
  heat_loss_coefficient: 3 W/(m^2*K)
  never_exceed_temperature: 118 degC
burners:
  count: 2
  power: 3 MW
  efficiency: 0.8
obstacles:
  - {name: powerline, distance: 150 m, width: 0 m, height: 30 m}
optimize:
  task: min_fuel
  horizon: auto                  # until the powerline is passed (tail 0 s), at most max_horizon (600 s)
  tail: 0 s
  intervals: 100                 # per 60 s of flight with horizon auto
  clearance_margin: 2 m
  reaction_delay: 1 s
  min_burn: 2 s
simulation:
  duration: 45 s
  step: 0.1 s
