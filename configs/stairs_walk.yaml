# The seed paper's small biped walking up stairs: horizontal treads 2 cm higher at
# every step (the CoM follows the mean incline). Flat rules keep their split on
# horizontal soles at different heights.
name: stairs_walk
description: >
  Seed paper's small biped (4 kg, CoM 0.25 m) walking 8 steps of 5 cm up
  stairs of 2 cm treads, one tread per step; the CoM rises with the mean incline.
motion:
  source: stairs
  rise: 0.02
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
