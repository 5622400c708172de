# Quasi-static multi-contact: a 60 kg human-sized body on both feet sweeps its CoM
# 0.25 m forward, past the toes, with a hand on a wall 0.5 m ahead; only the hand's
# push keeps the demand feasible at the end. Three contacts: biped-only strategies are
# skipped with a message.
name: hand_on_wall
description: >
  60 kg body, CoM 0.9 m high, feet 0.2 m apart (soles 0.22 m x 0.10 m), CoM swept from
  above the ankles to 0.14 m ahead of the toes in 2 s; the hand presses a vertical wall
  0.5 m ahead at 1.2 m.
motion:
  source: hand_on_wall
  sweep_start: 0.0
  sweep_end: 0.25
  duration: 2.0
  dt: 0.01
  wall_distance: 0.5
  hand_height: 1.2
robot: {mass: 60.0, com_height: 0.9}
contacts: {half_length: 0.11, half_width: 0.05, friction: 0.8, ankle_height: 0.08}
strategies: all
