"""Motion sources: they produce a :class:`Gait` (kinematics and support schedule),
which becomes the core :class:`~grfdist.Problem` through :meth:`Gait.to_problem`.

- :func:`lipm_walk` / :func:`human_walk`: LIPM walking generator (ZMP preview control)
  from a :class:`FootstepPlan`; :class:`FootSpring`: the paper's foot springs (eq. 15);
- :func:`trot`: a quadruped (N = 4);
- :func:`multibody_gait`: a pinocchio robot (:func:`build_biped`, :func:`load_urdf`,
  :func:`load_talos`) tracking a gait, demand with Ldot_G; :func:`demand_gap`.

The pinocchio-based names are imported on first use.
"""

from .footsteps import FootstepPlan, PlanError
from .gait import Gait
from .lipm import (HUMAN, HUMAN_PLAN, SMALL_BIPED, SMALL_BIPED_PLAN, TALOS, TALOS_PLAN, PointMassBiped,
                   human_walk, lipm_walk)
from .preview_gait import preview_gait
from .quadruped import QUADRUPED, QUADRUPED_NAMES, TROT_PLAN, Quadruped, trot
from .springs import FootSpring

_LAZY = {
    "BipedParameters": "biped_model", "build_biped": "biped_model",
    "RobotModel": "robot", "RobotModelError": "robot", "RobotUnavailable": "robot",
    "load_urdf": "robot", "load_talos": "robot", "talos_available": "robot",
    "IKError": "ik", "IKResult": "ik", "track": "ik",
    "multibody_gait": "multibody", "centroidal_motion": "multibody", "demand_gap": "multibody",
    "DemandGap": "multibody", "finite_difference_motion": "multibody",
}

__all__ = ["FootSpring", "FootstepPlan", "Gait", "HUMAN", "HUMAN_PLAN", "PlanError",
           "PointMassBiped", "QUADRUPED", "QUADRUPED_NAMES", "Quadruped", "SMALL_BIPED", "SMALL_BIPED_PLAN", "TALOS",
           "TALOS_PLAN", "TROT_PLAN", "human_walk", "lipm_walk", "preview_gait", "trot", *_LAZY]


def __getattr__(name):
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
