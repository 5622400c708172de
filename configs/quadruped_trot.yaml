# A trotting quadruped: four contacts, diagonal pairs in support. Biped-only strategies
# are skipped with a message.
name: quadruped_trot
description: >
  12 kg quadruped, CoM 0.30 m, feet 0.40 m x 0.20 m apart on 4 cm pads, trotting 10 steps
  of 6 cm (0.3 s diagonal support, 0.1 s four-foot transfer).
motion:
  source: quadruped
  plan: {n_steps: 10, step_length: 0.06, step_width: 0.20, single_support: 0.3, double_support: 0.1,
         step_height: 0.05, initial_standing: 1.0, final_standing: 1.0}
  stance_length: 0.40
  dt: 0.01
robot: {mass: 12.0, com_height: 0.30}
contacts: {half_length: 0.02, half_width: 0.02, friction: 0.7, ankle_height: 0.0}
strategies: all
