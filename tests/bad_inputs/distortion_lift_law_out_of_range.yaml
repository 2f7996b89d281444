# breaks: C_L + 1 s/m |u|: 5.9 at the 5.66 m/s slip
# expect-key: distortion.lift_per_slip
# expect: expected C_L + k |u| in [0, 5]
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
distortion:
  lift_per_slip: 1 s/m
