# The seed paper's small biped walking up a 10 degree slope (LIPM preview control in
# slope coordinates). Closed forms of flat ground substitute the least-norm split in
# double support and say so in the report.
name: slope_walk
description: >
  Seed paper's small biped (4 kg, CoM 0.25 m above the slope) walking 8 steps of 5 cm up
  a constant 10 degree slope; soles, CoM plane and ZMP reference on the slope.
motion:
  source: slope
  slope_deg: 10.0
  plan:
    n_steps: 8
    step_length: 0.05
    step_width: 0.08
    single_support: 0.6
    double_support: 0.2
    step_height: 0.02
  dt: 0.005
  zmp_travel: 0.03
robot:
  mass: 4.0
  com_height: 0.25
contacts:
  half_length: 0.05
  half_width: 0.03
  friction: 0.6
  ankle_height: 0.04
strategies: all
