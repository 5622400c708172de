# The built-in parametric 12-DoF biped (pinocchio) tracking the LIPM walk: the demand
# now includes the rate of angular momentum Ldot_G (the paper's eq. 2 in full).
name: multibody_biped
description: >
  Parametric 12-DoF biped (6 joints per leg, trunk on a free-flyer; 3.4 kg) tracking the
  small biped's LIPM walk by inverse kinematics; c, c'' and Ldot_G from pinocchio's
  centroidal dynamics. The paper's point-contact split leaves a yaw residual here.
motion:
  source: multibody
  model: parametric_biped
  plan: {n_steps: 6, step_length: 0.05, step_width: 0.08, single_support: 0.6, double_support: 0.2}
  dt: 0.005
robot: {com_height: 0.25}
contacts: {half_length: 0.05, half_width: 0.03, friction: 0.6, ankle_height: 0.045}
strategies: all
