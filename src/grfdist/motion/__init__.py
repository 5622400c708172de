"""Motion sources: they produce a :class:`Gait` (kinematics and support schedule),
which becomes the core :class:`~grfdist.Problem` through :meth:`Gait.to_problem`.

- :func:`lipm_walk` / :func:`human_walk`: LIPM walking generator (ZMP preview control)
  from a :class:`FootstepPlan`; :class:`FootSpring`: the paper's foot springs (eq. 15);
- :func:`trot`: a quadruped (N = 4);
- :func:`multibody_gait`: a pinocchio robot (:func:`build_biped`, :func:`load_urdf`,
  :func:`load_talos`) tracking a gait, demand with Ldot_G; :func:`demand_gap`.

Every name is imported from its module on first use (the pinocchio-based ones need it most).
"""

from ..lazy_names import lazy_attributes

# every name is loaded on first use: a config's motion section (grfdist check) needs
# the parameter classes, not the generators
_LAZY = {
    "FootstepPlan": "footsteps", "PlanError": "footsteps", "Gait": "gait",
    **dict.fromkeys(["HUMAN", "HUMAN_PLAN", "SMALL_BIPED", "SMALL_BIPED_PLAN", "TALOS", "TALOS_PLAN",
                     "PointMassBiped", "human_walk", "lipm_walk"], "lipm"),
    "preview_gait": "preview_gait",
    **dict.fromkeys(["QUADRUPED", "QUADRUPED_NAMES", "TROT_PLAN", "Quadruped", "trot"], "quadruped"),
    "FootSpring": "springs",
    "BipedParameters": "biped_model", "build_biped": "biped_model",
    "RobotModel": "robot", "RobotModelError": "robot", "RobotUnavailable": "robot",
    "load_urdf": "robot", "load_talos": "robot", "talos_available": "robot",
    "IKError": "ik", "IKResult": "ik", "track": "ik",
    "multibody_gait": "multibody", "centroidal_motion": "multibody", "demand_gap": "multibody",
    "DemandGap": "multibody", "finite_difference_motion": "multibody",
}

__all__ = sorted(_LAZY)

__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, __all__)
