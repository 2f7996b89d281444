# Case U of the seed paper (Daidzic, "Mathematical model and simulation of free
# balloon liftoff in the presence of surface winds", Figs. 2-4): an AX-9 hot-air
# balloon released from rest on the ground in an 11-kn uniform wind, undistorted
# envelope, envelope temperature held at 108 degC (no cooling, no burner).
#
# Run:  launchopt simulate problems/daidzic_case_u.yaml --out out/case_u
#
# A plain number is SI (temperatures in K); a string carries its unit.
name: Daidzic AX-9, 11 kn, undistorted envelope
balloon:
  envelope_volume: 3000 m^3
  inert_mass: 800 kg               # envelope, basket, burners, fuel, crew
  envelope_diameter: 18 m          # equatorial; A_ref = pi D^2 / 4
  lift_coefficient: 0.25           # envelope top, paper's estimate
  drag_coefficient_lateral: 0.7
  drag_coefficient_vertical: 0.5
  virtual_mass_coefficient: 0.25   # reproduces the printed half-time (REFERENCE.md)
site:
  pressure: 950 hPa                # ISA standard pressure at 540 m
  temperature: 20 degC
wind:
  profile: uniform
  speed: 11 kn                     # 5.66 m/s at the envelope
launch:
  envelope_temperature: 108 degC
  height: 0 m
  vertical_speed: 0 m/s
  ground_speed: 0 m/s
simulation:
  duration: 60 s
  method: cvodes
  step: 0.1 s
