# The least propane to clear the 30-m powerline of powerline_min_fuel.yaml on a gusty day:
# a lull drops the wind 5 s after release for 10 s, by up to 4 kn (1-cosine, wind.gusts), the
# mean wind is 11 kn give or take 1 kn, and the lift and lateral drag coefficients are known
# to +-20 %. One burn plan q(t), the same in every case (open loop: the pilot does not know
# which wind comes), must strike the line with a probability of at most 1 % (chance).
# Several values and a burn plan: a multi-scenario NLP over sampled scenarios (the draws at
# the design quantile of a 10,000-draw design sample, and the medians) with a back-off tuned
# on that sample, verified by a fresh 10,000-launch Monte Carlo (Wilson interval at 95 %).
#
# Run:  launchopt optimize problems/powerline_gusty_min_fuel.yaml --out out/gusty_min_fuel
name: AX-9, 11 kn with a lull, 30-m powerline 150 m downwind, 1 % risk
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
  speed: 11 kn
  gusts:
    - {start: 5 s, duration: 10 s, amplitude: -2 kn}   # a lull; its depth is uncertain below
launch:
  envelope_temperature: 110 degC
thermal:
  model: open_envelope
  heat_loss_coefficient: 3 W/(m^2*K)
  never_exceed_temperature: 118 degC
burners:
  count: 2
  power: 3 MW
  efficiency: 0.8
obstacles:
  - {name: powerline, distance: 150 m, width: 0 m, height: 30 m}
uncertainty:
  wind.speed: {normal: [11 kn, 1 kn]}
  wind.gusts[0].amplitude: {uniform: [-4 kn, 0 kn]}
  balloon.lift_coefficient: {uniform: [0.20, 0.30]}
  balloon.drag_coefficient_lateral: {triangular: [0.56, 0.70, 0.84]}
optimize:
  task: min_fuel
  horizon: auto
  tail: 0 s
  intervals: 100
  clearance_margin: 2 m
  reaction_delay: 1 s
  min_burn: 2 s
  robust:
    method: chance
    risk: 0.01                       # P(strike) at most 1 %
    confidence: 0.95                 # of the verification's Wilson interval
    samples: 10000
    seed: 1
simulation:
  duration: 45 s
  step: 0.1 s
