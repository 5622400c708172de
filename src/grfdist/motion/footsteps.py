"""Footstep plans: where the feet land and when (world frame, z up, SI units).

A plan describes a walk on flat ground (z = 0) as a sequence of *steps*. The feet are
split into two alternating *groups* (a biped: one foot each; a trotting quadruped: one
diagonal pair each); step i lifts one group and puts it down at the i-th pose of a
*centre line*:

- pose 0 is the start: centre ``s_0 = (0, 0)``, heading ``theta_0 = 0``;
- poses 1 .. n-1 advance by ``step_length`` along the chord of a turn:
  ``theta_i = theta_(i-1) + turn``,
  ``s_i = s_(i-1) + step_length (cos m_i, sin m_i)`` with ``m_i = (theta_(i-1) + theta_i) / 2``;
- pose n (the last, *closing* step) equals pose n-1: the last group lands beside the
  other one, so the walk ends standing with the feet together as at the start.

A foot f placed at pose i stands at ``s_i + Rz(theta_i) o_f`` with yaw ``theta_i``,
``o_f`` its offset in the centre-line frame (a biped: ``(0, +-step_width / 2)``).
The distance travelled is ``(n - 1) step_length`` and the heading turns by
``(n - 1) turn``.

Timing: standing still (``initial_standing``), a transfer with every foot down
(``double_support``), then for each step a swing phase (``single_support``) followed
by a transfer (``double_support``), and standing still again (``final_standing``).
"""

from __future__ import annotations

from typing import Literal, NamedTuple, Sequence

import numpy as np
from pydantic import Field

from ._params import Finite, Integer, parameters

from ..errors import GrfdistError

__all__ = ["FootstepPlan", "Phase", "PlanError", "centre_line", "footholds", "phases", "swing_group"]

#: largest heading change per step [rad]; beyond it the inner foot would cross the outer one
MAX_TURN = np.pi / 4


class PlanError(GrfdistError, ValueError):
    """Invalid footstep plan or walking parameter (the message names the field)."""


@parameters(PlanError)
class FootstepPlan:
    """Footstep plan of a walk on flat ground.

    ``n_steps`` steps (>= 1, the last one closing the feet together); ``step_length``
    [m] forward distance between successive footprints (negative walks backwards);
    ``step_width`` [m] lateral distance between the left and right feet's centres;
    ``turn`` [rad] heading change per step (positive: to the left, |turn| <= pi/4);
    ``single_support`` [s] duration of one swing; ``double_support`` [s] duration of a
    transfer with every foot down; ``step_height`` [m] swing-foot apex above the
    ground; ``first_swing`` side of the first swinging foot, ``"R"`` or ``"L"`` (a
    quadruped: the side of the front foot of the first swinging diagonal pair);
    ``initial_standing`` and ``final_standing`` [s] standing still at both ends. A
    preview-controlled CoM reacts to the first weight shift as soon as it enters the
    preview window; if it is in the window already at t = 0 (``initial_standing`` too
    short) the ZMP makes an excursion at the start: keep ``initial_standing`` near the
    preview time for a tall body (the human gait: 0.23 m excursion with 0.5 s, none
    beyond the 7 mm walking error with 1.6 s).
    Bad values raise :class:`PlanError` naming the field (``FootstepPlan.step_width
    must be positive, got -0.1``); in a config they name the dotted key.
    The defaults are those of the small biped (:data:`grfdist.motion.lipm.SMALL_BIPED`).
    """

    n_steps: Integer = Field(8, ge=1, description="steps, the last one closing the feet together")
    step_length: Finite = Field(0.05, description="m, forward (negative: backwards)")
    step_width: Finite = Field(0.08, gt=0, description="m, between the left and right feet")
    turn: Finite = Field(0.0, ge=-MAX_TURN, le=MAX_TURN,
                         description="rad per step, positive to the left, |turn| <= pi/4")
    single_support: Finite = Field(0.6, gt=0, description="s, one swing")
    double_support: Finite = Field(0.2, gt=0, description="s, one transfer")
    step_height: Finite = Field(0.02, gt=0, description="m, swing-foot apex")
    first_swing: Literal["R", "L"] = Field("R", description="side of the first swinging foot")
    initial_standing: Finite = Field(1.0, ge=0, description="s, standing still at the start")
    final_standing: Finite = Field(1.0, ge=0, description="s, standing still at the end")

    @property
    def duration(self) -> float:
        """Total duration [s] of the walk."""
        return (self.initial_standing + self.final_standing + self.double_support
                + self.n_steps * (self.single_support + self.double_support))


class Phase(NamedTuple):
    """One phase of the schedule: ``kind`` is ``"stand"`` (every foot down, still
    reference), ``"transfer"`` (every foot down, the load moves) or ``"swing"`` (step
    ``step`` in progress, its group in the air); ``start``/``end`` in s; ``step`` is
    1 .. n for swings and the number of completed steps otherwise."""

    kind: str
    start: float
    end: float
    step: int


def phases(plan: FootstepPlan) -> list[Phase]:
    """The phase sequence of ``plan`` (see the module docstring)."""
    out = []
    t = 0.0

    def add(kind, duration, step):
        nonlocal t
        if duration > 0:
            out.append(Phase(kind, t, t + duration, step))
            t += duration

    add("stand", plan.initial_standing, 0)
    add("transfer", plan.double_support, 0)
    for i in range(1, plan.n_steps + 1):
        add("swing", plan.single_support, i)
        add("transfer", plan.double_support, i)
    add("stand", plan.final_standing, plan.n_steps)
    return out


def centre_line(plan: FootstepPlan) -> tuple[np.ndarray, np.ndarray]:
    """Poses 0 .. n of the centre line: ``(centres (n+1, 2) [m], headings (n+1,) [rad])``."""
    n = plan.n_steps
    headings = np.zeros(n + 1)
    centres = np.zeros((n + 1, 2))
    for i in range(1, n):
        headings[i] = headings[i - 1] + plan.turn
        mid = 0.5 * (headings[i - 1] + headings[i])
        centres[i] = centres[i - 1] + plan.step_length * np.array([np.cos(mid), np.sin(mid)])
    headings[n], centres[n] = headings[n - 1], centres[n - 1]
    return centres, headings


def swing_group(step: int, groups: Sequence[Sequence[int]]) -> tuple[int, ...]:
    """Feet lifted by step ``step`` (1-based): ``groups[0]`` first, then alternating."""
    return tuple(groups[(step - 1) % 2])


def footholds(plan: FootstepPlan, offsets, groups: Sequence[Sequence[int]]) -> np.ndarray:
    """(n+1, N, 3) pose ``(x, y, yaw)`` of every foot after steps 0 .. n.

    ``offsets`` (N, 2) [m]: each foot's place in the centre-line frame; ``groups``: the
    two alternating groups of feet indices (``groups[0]`` swings first). Every foot
    starts at pose 0 and moves to pose i at each step i of its group.
    """
    offsets = np.asarray(offsets, dtype=float)
    n_feet = offsets.shape[0]
    listed = sorted(k for g in groups for k in g)
    if len(groups) != 2 or listed != list(range(n_feet)):
        raise PlanError(f"groups must split the feet 0 .. {n_feet - 1} into two groups, got {groups}")
    centres, headings = centre_line(plan)

    def place(i, f):
        c, s = np.cos(headings[i]), np.sin(headings[i])
        ox, oy = offsets[f]
        return (centres[i, 0] + c * ox - s * oy, centres[i, 1] + s * ox + c * oy, headings[i])

    poses = np.empty((plan.n_steps + 1, n_feet, 3))
    poses[0] = [place(0, f) for f in range(n_feet)]
    for i in range(1, plan.n_steps + 1):
        poses[i] = poses[i - 1]
        for f in swing_group(i, groups):
            poses[i, f] = place(i, f)
    return poses
