# Case D of the seed paper (Figs. 5-7): the AX-9 of case U with a distorted envelope and
# enhanced cooling. It rose 4 m undisturbed behind a shelter, climbing at 0.5 m/s, then met
# the full 12-kn wind as a step: here the release is at 4 m with no ground speed, in uniform
# wind, so the slip speed jumps to 6.2 m/s at t = 0. No burner during the 60 s.
#
# The paper's distortion and cooling laws ("semi-empirical, linear in slip speed") are not
# printed; the `distortion:` block below uses launchopt's documented defaults
# (launchopt.params.Distortion.case_d_defaults, fitted by scripts/calibrate_case_d.py to the
# paper's printed figures), written out so they can be changed.
#
# Run:  launchopt simulate problems/daidzic_case_d.yaml --out out/case_d
name: Daidzic AX-9, 12 kn, distorted envelope with enhanced cooling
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
  speed: 12 kn
launch:
  envelope_temperature: 115 degC
  height: 4 m
  vertical_speed: 0.5 m/s
thermal:
  model: open_envelope
  heat_loss_coefficient: 0 W/(m^2*K)     # the paper: no net heat change without slip flow
distortion:                              # least-squares fit to the paper's figures (scripts/calibrate_case_d.py)
  volume_loss_per_slip: 0.034102 s/m     # V = V0 (1 - 0.034102 |u|): -21 % at 6.2 m/s
  lateral_drag_per_slip: 0.025055 s/m    # C_Dx = 0.7 + 0.025055 |u|
  vertical_drag_per_slip: 0.01001 s/m    # C_Dz = 0.5 + 0.01001 |u|
  lift_per_slip: 0.001442 s/m            # C_L = 0.25 + 0.001442 |u|
  heat_loss_per_slip: 0.037147 W/(m^2*K)/(m/s)   # forced-convection loss U = 0.037147 |u|
ground:
  after_contact: continue                # the paper's balloon rebounds
simulation:
  duration: 60 s
  method: cvodes
  step: 0.1 s
