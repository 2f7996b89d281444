# breaks: a 1-m^3 envelope of 1 g, less than the lightest fabric over its area
# expect-key: balloon.inert_mass
# expect: expected an inert mass in [0.0242, 2] kg for a 1 m^3 envelope (at least 5 g/m^2 of fabric
name: Daidzic AX-9, 11 kn, undistorted envelope
balloon:
  envelope_volume: 1 m^3
  inert_mass: 1 g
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
  speed: 11 kn
launch:
  envelope_temperature: 108 degC
  height: 0 m
  vertical_speed: 0 m/s
  ground_speed: 0 m/s
simulation:
  duration: 60 s
  method: cvodes
  step: 0.1 s
