# breaks: released at rest behind a shelter (no slip), meeting 40 m/s above it with C_Dx 5
# expect-key: balloon
# expect: at the largest slip speed below the ceiling
name: Daidzic AX-9, 11 kn, undistorted envelope
balloon:
  envelope_volume: 3000 m^3
  inert_mass: 800 kg
  envelope_diameter: 18 m
  lift_coefficient: 0.25
  drag_coefficient_lateral: 5
  drag_coefficient_vertical: 0.5
  virtual_mass_coefficient: 0.25
site:
  pressure: 950 hPa
  temperature: 20 degC
wind:
  profile: shelter
  speed: 40 m/s
  shelter_height: 8 m
  sheltered_speed: 0 m/s
launch:
  envelope_temperature: 108 degC
  height: 0 m
  vertical_speed: 0 m/s
  ground_speed: 0 m/s
simulation:
  duration: 60 s
  method: cvodes
  step: 0.1 s
