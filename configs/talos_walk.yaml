# Talos (PAL Robotics, from example-robot-data) walking: needs the optional extra,
#   .venv/bin/pip install -e '.[robots]'
name: talos_walk
description: >
  Talos humanoid (about 100 kg) tracking a LIPM walk of 7 steps of 20 cm by inverse
  kinematics; demand from pinocchio's centroidal dynamics.
motion:
  source: multibody
  model: talos
  plan: {n_steps: 7, step_length: 0.2, step_width: 0.17, single_support: 0.8, double_support: 0.2,
         step_height: 0.05, initial_standing: 1.6, final_standing: 1.0}
  dt: 0.005
  zmp_travel: 0.06
robot: {com_height: 0.85}
contacts: {half_length: 0.10, half_width: 0.05, friction: 0.8, ankle_height: 0.107}
strategies: all
