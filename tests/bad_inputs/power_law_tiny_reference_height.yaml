# breaks: a power law with reference_height 0.001 m and exponent 1, launched at 5000 m: 2.5e7 m/s aloft (was accepted)
# expect-key: wind
# expect: expected a wind of at most 60 m/s at every height the flight can reach
name: Daidzic AX-9, 11 kn, undistorted envelope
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
  profile: power_law
  speed: 11 kn
  reference_height: 0.001 m
  exponent: 1
launch:
  envelope_temperature: 108 degC
  height: 5000 m
  vertical_speed: 0 m/s
  ground_speed: 0 m/s
simulation:
  duration: 60 s
  method: cvodes
  step: 0.1 s
