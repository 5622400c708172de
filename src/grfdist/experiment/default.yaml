# The default experiment: the seed paper's small biped walking straight (LIPM preview
# control), every registered strategy that handles two feet.
name: default
description: >
  Seed paper's small 12-DoF biped (4 kg, CoM 0.25 m) walking 8 steps of 5 cm; the demand
  comes from ZMP preview control of the cart-table model. Every registered strategy
  splits it between the feet.
motion:
  source: generator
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
