# How hot must the AX-9 of case U be at release to clear the powerline 150 m downwind when the
# mast by the field reads a sheared wind and the forecast has a lull? The wind is the mast's
# table (a monotone cubic through the readings, constant above the top one) with a 1-cosine
# lull of 4 kn over the first 20 s after release. A lull takes the slip, and the lift it
# carries, away while the balloon climbs: it needs a hotter envelope than the steady reading
# (381.67 K for the table alone, 382.10 K with the lull).
#
# Run:  launchopt optimize problems/gusty_mast_min_temperature.yaml --out out/gusty
#       launchopt simulate problems/gusty_mast_min_temperature.yaml --out out/gusty_sim
name: AX-9, mast profile and a 4-kn lull, powerline 150 m downwind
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
  profile: table                 # a mast or pilot-balloon reading; speed: its first speed (default)
  heights: [0 m, 5 m, 10 m, 20 m, 40 m]
  speeds: [8 kn, 10 kn, 11 kn, 12 kn, 13 kn]
  gusts:                         # added at every height; a negative amplitude is a lull
    - {start: 0 s, duration: 20 s, amplitude: -4 kn}
launch:
  envelope_temperature: 108 degC   # the starting guess for `simulate`; optimize chooses its own
obstacles:
  - {name: powerline, distance: 150 m, width: 0 m, height: 15 m}
optimize:
  task: min_launch_temperature
  horizon: auto
  tail: 0 s
  intervals: 60                  # per 60 s; a shorter lull may want more (the verification says)
  clearance_margin: 2 m
  max_envelope_temperature: 120 degC
simulation:
  duration: 60 s
  step: 0.1 s
