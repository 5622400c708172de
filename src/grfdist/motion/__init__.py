"""Motion sources: they produce a :class:`Gait` (kinematics and support schedule),
which becomes the core :class:`~grfdist.Problem`."""

from .gait import Gait

__all__ = ["Gait"]
