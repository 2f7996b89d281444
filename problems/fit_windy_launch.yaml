# The scenario to fit the example log problems/fit_windy_launch.csv (a SYNTHETIC log:
# simulation plus realistic GPS noise, see its header). The coefficients below are
# the PRIOR guesses (the paper's values), the starting point of the fit; the log was
# made with other, "true" values, listed in its header.
#
# Run:  launchopt fit problems/fit_windy_launch.csv --scenario problems/fit_windy_launch.yaml \
#           --out out/fit --release-time 5 --launch-elevation 540 \
#           --free lift_coefficient,drag_coefficient_lateral,drag_coefficient_vertical,heat_loss_coefficient
#
# The log records its own burner use (burner_fraction column), so this file has no
# burn schedule; simulated on its own (launchopt simulate) it is a launch without burns.
name: AX-9 windy launch, fit to a logged flight (synthetic)
balloon:
  envelope_volume: 3000 m^3
  inert_mass: 800 kg
  envelope_diameter: 18 m
  lift_coefficient: 0.25           # prior: the paper's estimate
  drag_coefficient_lateral: 0.7    # prior
  drag_coefficient_vertical: 0.5   # prior
  virtual_mass_coefficient: 0.25   # held fixed
site:
  pressure: 950 hPa
  temperature: 20 degC
wind:
  profile: uniform
  speed: 11 kn
launch:
  envelope_temperature: 108 degC   # measured by the crown thermistor at release
thermal:
  model: open_envelope
  heat_loss_coefficient: 3 W/(m^2*K)   # prior
burners:
  count: 2
  power: 3 MW
  efficiency: 0.8
simulation:
  duration: 60 s
  step: 0.1 s
