# breaks: a 250-character name (a 100-KB name made simulate with plots take 62 s)
# expect-key: name
# expect: expected a text of at most 200 characters
name: AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 AX-9 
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
