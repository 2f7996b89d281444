# breaks: a 1-m^3 toy balloon of 50 g released into a 30 m/s wind
# expect-key: balloon
# expect: expected an acceleration of at most 10 g
name: Daidzic AX-9, 11 kn, undistorted envelope
balloon:
  envelope_volume: 1 m^3
  inert_mass: 50 g
  envelope_diameter: 1.24 m
  lift_coefficient: 0.25
  drag_coefficient_lateral: 0.7
  drag_coefficient_vertical: 0.5
  virtual_mass_coefficient: 0.25
site:
  pressure: 950 hPa
  temperature: 20 degC
wind:
  profile: uniform
  speed: 30 m/s
launch:
  envelope_temperature: 108 degC
  height: 0 m
  vertical_speed: 0 m/s
  ground_speed: 0 m/s
simulation:
  duration: 60 s
  method: cvodes
  step: 0.1 s
