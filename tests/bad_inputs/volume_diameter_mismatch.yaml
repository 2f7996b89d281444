# breaks: 10^6 m^3 with a 1-cm equatorial diameter (was accepted)
# expect-key: balloon.envelope_diameter
# expect: half to twice the 124-m sphere of that volume
name: Daidzic AX-9, 11 kn, undistorted envelope
balloon:
  envelope_volume: 1e6 m^3
  inert_mass: 800 kg
  envelope_diameter: 1 cm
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
