# breaks: a 1 /s gradient read 100 m above the basket: 106 m/s at release, 212 g (was accepted)
# expect-key: wind
# expect: got 2.11e+03 m/s at 2000 m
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
  profile: linear
  speed: 11 kn
  gradient: 1 1/s
  height_offset: 100 m
launch:
  envelope_temperature: 108 degC
  height: 0 m
  vertical_speed: 0 m/s
  ground_speed: 0 m/s
simulation:
  duration: 60 s
  method: cvodes
  step: 0.1 s
