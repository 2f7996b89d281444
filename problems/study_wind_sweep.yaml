# Study: the AX-9 of the paper's case U (problems/daidzic_case_u.yaml) over surface
# wind 0-16 kn and inert mass 750-900 kg. For each pair: the maximum height within
# the minute after release, and whether the basket touches the ground again.
# With the envelope held at 108 degC, the heavier balloons lift off only on the
# aerodynamic lift of the wind (paper Eq. 5) and come back down when it fades.
#
# Run:  launchopt study problems/study_wind_sweep.yaml --out out/wind_sweep [--workers 4] [--resume]
#
# The scenario below is a complete scenario (the base of every point); the
# study block sets dotted keys on it. A plain number is SI, a string carries its unit.
name: AX-9 wind x inert mass sweep, 108 degC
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
  profile: uniform
  speed: 11 kn                     # swept below
launch:
  envelope_temperature: 108 degC
simulation:
  duration: 60 s
  method: cvodes
  step: 0.1 s
study:
  task: simulate
  grid:                            # Cartesian product; the last key varies fastest
    wind.speed: {start: 0 kn, stop: 16 kn, num: 17}
    balloon.inert_mass: [750 kg, 775 kg, 800 kg, 825 kg, 850 kg, 875 kg, 900 kg]
  outputs: [max_height_m, final_height_m]   # summary fields the figures show
