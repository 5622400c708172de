# How the split of each strategy changes with the step length of the small biped.
name: sweep_step_length
description: Small biped walking with step lengths from 3 cm to 7 cm (LIPM preview control).
motion:
  source: generator
  plan:
    n_steps: 6
    step_length: 0.05
  dt: 0.005
strategies: all
output:
  samples: false
  figures: false
sweep:
  grid:
    motion.plan.step_length: [0.03, 0.05, 0.07]
  executor: local
  jobs: 2
