"""Walks of the LIPM generator on uneven ground: a constant slope and stairs.

Slope (angle ``theta`` [rad], rising along the world x axis): the walk is planned in
slope coordinates (x uphill, z the slope normal) and turned into the world by
``R_s = Ry(-theta)`` (columns: uphill ``(cos, 0, sin)``, across ``(0, 1, 0)``, normal
``(-sin, 0, cos)``). In those coordinates gravity is ``(-g sin, 0, -g cos)``; with the
CoM on the plane at ``com_height`` h above the slope, the point-mass ZMP on the slope
obeys ``x'' = (g cos / h)(x - p_x) - g sin``. The generator is therefore run with
gravity ``g cos theta`` and its CoM moved uphill by ``h tan theta``: then
``x'' = (g cos / h)(x - h tan - p)`` holds with p the generator's ZMP, which is its
reference on the slope. Soles lie on the slope, frames ``R_s Rz(yaw)``; swing feet
lift along the normal.

Stairs (``rise`` [m] per step, straight walks forward only): each foothold stands on
the tread ``round(x / step_length)`` at height ``rise`` times that index, horizontal;
a swing foot climbs linearly with its forward progress (``rise x / step_length``)
on top of its lift. The CoM follows the stairs' mean incline,
``c_z = com_height + rise c_x / step_length``, so ``c''_z = (rise / step_length) c''_x``
and the demand includes that vertical acceleration; the ZMP reference is the flat
one, so the ZMP of the resulting demand departs from it slightly.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .footsteps import FootstepPlan, PlanError
from .gait import Gait
from .lipm import SMALL_BIPED, SMALL_BIPED_PLAN, PointMassBiped, lipm_walk

__all__ = ["slope_frame", "slope_walk", "stairs_walk"]


def slope_frame(theta: float) -> np.ndarray:
    """(3, 3) world from slope coordinates, slope rising by ``theta`` [rad] along x."""
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def _yaw_frames(yaw: np.ndarray) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    out = np.zeros(yaw.shape + (3, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c, -s, s, c
    out[..., 2, 2] = 1.0
    return out


def slope_walk(plan: FootstepPlan = SMALL_BIPED_PLAN, body: PointMassBiped = SMALL_BIPED, *,
               slope: float, gravity: float = 9.81, **options) -> Gait:
    """The walk of :func:`~grfdist.motion.lipm.lipm_walk` on a slope of ``slope`` [rad]
    (|slope| < pi/3; positive: uphill along +x), see the module docstring; ``options``
    as for ``lipm_walk``. ``info["slope"]`` holds the angle, ``info["slope_frame"]`` R_s."""
    theta = float(slope)
    if not abs(theta) < np.pi / 3:
        raise PlanError(f"slope must be within +-60 degrees, got {np.degrees(theta):.3g} degrees")
    flat = lipm_walk(plan, body, gravity=gravity * np.cos(theta), **options)
    R = slope_frame(theta)
    com = flat.com + [body.com_height * np.tan(theta), 0.0, 0.0]
    to_world = lambda v: None if v is None else v @ R.T
    frames = np.einsum("ij,tnjk->tnik", R, _yaw_frames(flat.foot_yaw))
    info = dict(flat.info, slope=theta, slope_frame=R)
    return replace(flat, com=to_world(com), com_acc=to_world(flat.com_acc), feet=to_world(flat.feet),
                   zmp_ref=to_world(flat.zmp_ref), gravity=gravity, foot_rotation=frames, info=info)


def stairs_walk(plan: FootstepPlan = SMALL_BIPED_PLAN, body: PointMassBiped = SMALL_BIPED, *,
                rise: float, **options) -> Gait:
    """The walk of :func:`~grfdist.motion.lipm.lipm_walk` up (``rise`` > 0) or down
    stairs of one tread per step (module docstring); needs a straight plan
    (``turn = 0``) walking forward. ``info["tread_height"]`` (T, N) is the tread
    height under each foot."""
    if plan.turn != 0 or plan.step_length <= 0:
        raise PlanError("stairs need a straight plan walking forward (turn = 0, step_length > 0)")
    flat = lipm_walk(plan, body, **options)
    progress = flat.feet[..., 0] / plan.step_length
    tread = np.where(flat.support, np.round(progress), progress) * float(rise)
    feet = flat.feet.copy()
    feet[..., 2] += tread
    slope = float(rise) / plan.step_length
    com, acc = flat.com.copy(), flat.com_acc.copy()
    com[:, 2] += slope * flat.com[:, 0]
    acc[:, 2] = slope * flat.com_acc[:, 0]
    info = dict(flat.info, tread_height=tread, rise=float(rise))
    return replace(flat, com=com, com_acc=acc, feet=feet, info=info)
