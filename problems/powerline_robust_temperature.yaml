# The powerline of powerline_min_temperature.yaml, but the forecast says 9-13 kn: the least
# release temperature that clears the line for EVERY wind in that range (worst case). One
# release temperature, flown without correction (open loop), is the decision of every
# scenario of one multi-scenario NLP: the two ends of the range, plus any wind a fine scan
# (10,000 winds on the compiled batch grid) finds striking. Then a fresh 10,000-launch Monte
# Carlo (winds uniform over the range) reports P(strike).
#
# Run:  launchopt optimize problems/powerline_robust_temperature.yaml --out out/robust_temperature
name: AX-9, 9-13 kn, powerline 150 m downwind, worst case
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
  speed: 11 kn                       # the forecast's middle; the uncertainty below replaces it
launch:
  envelope_temperature: 108 degC     # the starting guess for `simulate`; optimize chooses its own
obstacles:
  - {name: powerline, distance: 150 m, width: 0 m, height: 15 m}
uncertainty:
  wind.speed: {interval: [9 kn, 13 kn]}   # every wind in it (worst_case); or {normal: [11 kn, 1.5 kn]} for chance
optimize:
  task: min_launch_temperature
  horizon: auto
  tail: 0 s
  intervals: 60
  clearance_margin: 2 m
  max_envelope_temperature: 120 degC
  robust:
    method: worst_case               # worst_case | chance (then risk: 0.01)
    samples: 10000                   # the verification scan and Monte Carlo (at least 10,000)
    seed: 1
simulation:
  duration: 60 s
  step: 0.1 s
