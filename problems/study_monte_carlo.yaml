# Study: how likely is the basket to touch the ground again within the minute after
# release, for the AX-9 of case U (problems/daidzic_case_u.yaml) at 11 kn, when the
# envelope's lift coefficient C_L, lateral drag coefficient C_Dx and virtual-mass
# coefficient C_vm are uncertain by +-20 % around the paper's values?
# The answer is a probability with its 95 % (Wilson) interval, in study.json and
# in the histogram's title.
#
# Run:  launchopt study problems/study_monte_carlo.yaml --out out/monte_carlo [--workers 4] [--resume]
name: AX-9 case U at 11 kn, uncertain aerodynamics
balloon:
  envelope_volume: 3000 m^3
  inert_mass: 800 kg               # case U: at the nominal coefficients it clears the ground (16 m at 60 s)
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
simulation:
  duration: 60 s
  method: cvodes
  step: 0.1 s
study:
  task: simulate
  monte_carlo:
    samples: 400
    seed: 20240611                 # required: the same seed gives the same samples (and --resume)
    event: ground_contact          # quantity of interest: P(the basket touches the ground after lift-off)
    confidence: 0.95
    distributions:                 # +-20 % around the paper's values
      balloon.lift_coefficient: {uniform: [0.20, 0.30]}
      balloon.drag_coefficient_lateral: {triangular: [0.56, 0.70, 0.84]}
      balloon.virtual_mass_coefficient: {normal: [0.25, 0.025]}   # sd 10 %: +-20 % is two sd
  outputs: [max_height_m]
