# Launch envelope of the AX-9 (problems/daidzic_case_u.yaml): for each surface wind and
# inert mass, the least envelope temperature at release that clears a 15-m powerline
# 150 m downwind by 2 m within the minute after release (frozen envelope, no burner),
# verified by re-simulation. Points that would need more than the 120 degC never-exceed
# temperature are infeasible records (success false), marked on the chart.
#
# Run:  launchopt study problems/study_launch_envelope.yaml --out out/launch_envelope [--workers 2]
name: AX-9 launch envelope, powerline 150 m downwind
balloon:
  envelope_volume: 3000 m^3
  inert_mass: 800 kg               # swept below
  envelope_diameter: 18 m
  lift_coefficient: 0.25
  drag_coefficient_lateral: 0.7
  drag_coefficient_vertical: 0.5
  virtual_mass_coefficient: 0.25
site:
  pressure: 950 hPa
  temperature: 20 degC
wind:
  speed: 11 kn                     # swept below
launch:
  envelope_temperature: 108 degC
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
study:
  task: min_launch_temperature
  grid:
    wind.speed: {start: 0 kn, stop: 16 kn, num: 9}
    balloon.inert_mass: [700 kg, 750 kg, 800 kg, 850 kg, 900 kg]
  outputs: [min_launch_temperature_K]
