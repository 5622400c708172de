# The seed paper's setting: a small 12-DoF biped walking straight, its foot springs
# (eq. 15) deciding when a foot supports, every strategy side by side.
name: paper_biped_walk
description: >
  Small biped (4 kg, CoM 0.25 m, soles 10 cm x 6 cm, ankle 4 cm) walking 10 steps of 5 cm.
  Support comes from the paper's foot-spring rule (k_s = 300 N/m, h_min = 0.039 m,
  h_max = 0.049 m, support when R >= 3 N) applied to the swing-foot lift.
motion:
  source: generator
  plan:
    n_steps: 10
    step_length: 0.05
    step_width: 0.08
    single_support: 0.6
    double_support: 0.2
    step_height: 0.02
  dt: 0.005
  zmp_travel: 0.03
  support_from: springs
  spring: {stiffness: 300.0, h_min: 0.039, h_max: 0.049}
robot: {mass: 4.0, com_height: 0.25}
contacts: {half_length: 0.05, half_width: 0.03, friction: 0.6, ankle_height: 0.04}
strategies: all
