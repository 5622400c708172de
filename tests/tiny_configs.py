"""Small configurations the command-line tests share (they run in a fraction of a second)."""

#: a one-step generated walk, one strategy, no figures or samples
SMALL = """\
name: small
motion:
  source: generator
  plan: {n_steps: 1, initial_standing: 0.2, final_standing: 0.2}
  dt: 0.01
strategies:
  - name: pseudo_inverse
output: {figures: false, samples: false}
"""
