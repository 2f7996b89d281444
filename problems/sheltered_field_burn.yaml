# A launch from a sheltered field: calm below the 8-m tree line, 12 kn above it, with
# the burner worked after release. Not from the paper: an example of the wind profiles,
# the open-envelope heat balance and a burn schedule.
#
# Run:  launchopt simulate problems/sheltered_field_burn.yaml --out out/sheltered
name: AX-9 from a sheltered field, 12 kn above the trees, two burns
balloon:
  envelope_volume: 3000 m^3
  inert_mass: 800 kg
  envelope_diameter: 18 m
  lift_coefficient: 0.25
  drag_coefficient_lateral: 0.7
  drag_coefficient_vertical: 0.5
  virtual_mass_coefficient: 0.25
site:
  pressure_altitude: 540 m
  temperature: 20 degC
wind:
  profile: shelter
  speed: 12 kn                 # above the shelter
  shelter_height: 8 m          # tree line
  sheltered_speed: 1 kn        # light air in the lee
  transition_width: 1 m
launch:
  envelope_temperature: 112 degC
thermal:
  model: open_envelope
  heat_loss_coefficient: 3 W/(m^2*K)     # still-air loss, ~0.15 degC/s at 100 K superheat
  never_exceed_temperature: 120 degC
burners:
  count: 2
  power: 3 MW
  efficiency: 0.8
  schedule:
    - {start: 0 s, end: 3 s, burners: 2}
    - {start: 12 s, end: 16 s, burners: 1}
distortion:                    # the documented defaults, with no extra cooling
  heat_loss_per_slip: 0 W/(m^2*K)/(m/s)
simulation:
  duration: 60 s
  step: 0.1 s
