"""Whole-body centre of mass and rate of angular momentum from markers (a 15-segment model).

The demand of a walking trial without force plates: ``F = m (c'' - g)`` and
``Ldot_G = d/dt sum_i [m_i (c_i - G) x (c_i' - G') + R_i I_i R_i^T w_i]`` over the
segments i (mass m_i, centre of mass c_i, rotation R_i with columns the segment axes,
central inertia I_i in the segment frame, angular velocity w_i with
``[w_i]x = R_i' R_i^T``), with ``G = sum_i m_i c_i / m``.

Segment inertial parameters (Dumas, Cheze & Verriest 2007, in the tables of Dumas &
Wojtusch 2018) and joint-centre regressions, per sex, with their sources and checks:
:mod:`.segment_tables` (:data:`TABLES`, re-exported here).

Products of inertia are neglected: the segments' own spin (the ``R_i I_i R_i^T w_i``
term) is a small part of ``Ldot_G`` in walking next to their motion about the
whole-body CoM. For left segments the z
components are mirrored. The masses are renormalised to add up to the body mass.
Unknown sex: the mean of the male and female tables.

Joint centres and segment lengths from the markers (roles of
:data:`grfdist.human.recordings.settings.BODY_SIDE_ROLES`; median lengths over the trial):

- pelvis: ISB frame from the iliac spines; hip and lumbar joint centres at
  ``midASIS + w (a_x X + a_y Y + a_z Z)``, ``w`` the inter-ASIS distance, ``a`` the
  regression of Dumas & Wojtusch (2018) (:data:`PELVIS_JOINTS`); pelvis length: lumbar
  joint centre to the hips' projection on the sagittal plane;
- torso: cervical joint centre ``C7 + t k (cos a u + sin a v)`` with ``t = |SJN - C7|``,
  ``u`` along C7 -> SJN, ``v`` perpendicular and up in the trunk's sagittal plane
  (plane of C7, SJN and the lumbar joint centre), ``k = 0.55, a = 8 deg`` (male),
  ``0.53, 14 deg`` (female); shoulder centres from the acromion markers likewise with
  ``0.33, -11 deg`` / ``0.36, -5 deg`` (Dumas et al. 2007; their checks: :mod:`.segment_tables`);
- head and neck (no head markers in the shared laboratory): an estimate, the head's
  SCS is the torso's (the head moves with the trunk), its length the torso length
  times the table's reference ratio (278 / 477 male, 243 / 429 female);
- arms and legs (:mod:`.limbs`): elbow, wrist, knee and ankle centres at the midpoints of
  their lateral and medial markers, hand and foot to the metacarpal / metatarsal heads;
  without its medial marker a centre is the lateral one moved medially by half a width
  estimated from another width of the subject with the ratios of
  :attr:`LabSettings.medial_widths <grfdist.human.recordings.settings.LabSettings>`
  (:class:`.medial_widths.MedialWidths`: the shared laboratory's medians by default).

Filtering: every marker is low-pass filtered with a zero-lag Butterworth filter
(second order, run forward and backward with :func:`scipy.signal.filtfilt`, so fourth
order in effect, -6 dB at the cut-off) before anything is differentiated; velocities
and accelerations are derivatives of cubic splines through the filtered frames (odd
padding of 9 frames; longer or other padding moves no shared score by 0.01 % BW).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import butter, filtfilt

from ..recordings.lab_frames import to_z_up
from ..recordings.readers import MarkerData
from ...errors import GrfdistError
from .geometry import median_length, unit
from .limbs import add_limbs
from .medial_widths import MedialWidths
from .segment_tables import HEAD_TO_TORSO, PELVIS_JOINTS, SEXES, TABLES, TRUNK_JOINTS, mean_entry

__all__ = ["BodyDemand", "BodyModel", "SegmentError", "TABLES", "body_demand", "body_model", "low_pass"]

SIDES = ("left", "right")
LIMB_SEGMENTS = ("arm", "forearm", "hand", "thigh", "shank", "foot")
#: per side, the factor of a right-side offset in a segment frame (left: z mirrored)
_MIRROR = {"left": np.array([1.0, 1.0, -1.0]), "right": np.ones(3)}


class SegmentError(GrfdistError, ValueError):
    """Markers that do not define the body model; the message names the marker."""


def _param(table: Mapping, sex: str | None):
    """The male or female entry, or their mean for an unknown sex."""
    if sex is None:
        return mean_entry(table["male"], table["female"])
    if sex not in SEXES:
        raise SegmentError(f"sex must be 'male', 'female' or None, got {sex!r}")
    return table[sex]


def low_pass(signal: np.ndarray, rate: float, cutoff: float) -> np.ndarray:
    """Zero-lag Butterworth low-pass along axis 0: second order, forward and backward
    (:func:`scipy.signal.filtfilt`), ``cutoff`` [Hz] at sampling ``rate`` [Hz]."""
    if not 0 < cutoff < rate / 2:
        raise SegmentError(f"marker cut-off {cutoff} Hz must lie in (0, {rate / 2}) Hz "
                           f"(half the marker rate {rate} Hz)")
    b, a = butter(2, cutoff / (rate / 2))
    if signal.shape[0] <= 3 * max(len(a), len(b)):
        raise SegmentError(f"{signal.shape[0]} marker frames are too few to filter")
    return filtfilt(b, a, signal, axis=0)


@dataclass(frozen=True)
class BodyModel:
    """The segments at the marker frames: ``time`` (F,) s; per segment name (``pelvis``,
    ``torso``, ``head``, ``left_thigh``, ...): ``masses`` [kg], ``coms`` (F, 3) m,
    ``rotations`` (F, 3, 3) (columns: segment x, y, z in grfdist's frame),
    ``inertias`` (3, 3) kg m^2 central inertia in the segment frame; ``notes`` the
    estimates taken; ``origins`` (F, 3) m the segment's proximal joint centre (the
    ``left_shank``'s is the left knee centre, the ``left_foot``'s the left ankle's)."""

    time: np.ndarray
    masses: dict
    coms: dict
    rotations: dict
    inertias: dict
    notes: tuple = ()
    origins: dict = field(default_factory=dict)

    @property
    def mass(self) -> float:
        return float(sum(self.masses.values()))

    @property
    def com(self) -> np.ndarray:
        """(F, 3) whole-body centre of mass [m]."""
        return sum(self.masses[s] * self.coms[s] for s in self.masses) / self.mass

    def angular_momentum(self) -> np.ndarray:
        """(F, 3) angular momentum about the whole-body CoM [kg m^2/s]:
        ``sum_i m_i (c_i - G) x (c_i' - G') + R_i I_i R_i^T w_i`` (spline derivatives)."""
        t = self.time
        g = self.com
        g_dot = CubicSpline(t, g).derivative()(t)
        total = np.zeros_like(g)
        for s, m in self.masses.items():
            c = self.coms[s]
            c_dot = CubicSpline(t, c).derivative()(t)
            total += m * np.cross(c - g, c_dot - g_dot)
            r = self.rotations[s]
            r_dot = CubicSpline(t, r.reshape(len(t), 9)).derivative()(t).reshape(r.shape)
            skew = r_dot @ np.swapaxes(r, 1, 2)
            w = 0.5 * np.stack([skew[:, 2, 1] - skew[:, 1, 2], skew[:, 0, 2] - skew[:, 2, 0],
                                skew[:, 1, 0] - skew[:, 0, 1]], axis=1)
            world_inertia = r @ self.inertias[s] @ np.swapaxes(r, 1, 2)
            total += np.einsum("tij,tj->ti", world_inertia, w)
        return total


def _markers_z_up(markers: MarkerData, body: Mapping, frame, cutoff: float | None,
                  notes: list) -> dict:
    """role -> (F, 3) filtered marker in grfdist's frame [m]; roles keyed 'trunk.c7',
    'left.asis', ... (absent markers left out)."""
    scale = markers.scale_to_metres()
    out = {}
    for part, roles in body.items():
        for role, name in roles.items():
            if name is None:
                continue
            if name not in markers.positions:
                notes.append(f"marker {name} ({part} {role}) is not in the file")
                continue
            xyz = to_z_up(markers.positions[name], frame, scale)
            seen = np.isfinite(xyz).all(axis=1)
            if seen.sum() < 4:
                notes.append(f"marker {name} ({part} {role}) is seen in fewer than 4 frames")
                continue
            if not seen.all():
                xyz = CubicSpline(markers.time[seen], xyz[seen])(markers.time)
            out[f"{part}.{role}"] = xyz if cutoff is None else low_pass(xyz, markers.rate, cutoff)
    return out


def body_model(markers: MarkerData, body_markers: Mapping, frame, mass: float,
               sex: str | None = None, cutoff: float | None = 6.0,
               widths: MedialWidths | None = None) -> BodyModel:
    """The 15-segment model of a subject of ``mass`` [kg] and ``sex`` ('male',
    'female', None: mean tables) from ``markers`` (laboratory ``frame``, see
    :mod:`.frames`); ``body_markers`` maps parts and roles to marker names
    (:attr:`LabSettings.body_markers`); ``cutoff`` [Hz] of the low-pass (None: none);
    ``widths``: the ratios that place a joint centre without its medial marker
    (:attr:`LabSettings.medial_widths`; None: :class:`.medial_widths.MedialWidths`'s defaults)."""
    if not (np.isfinite(mass) and mass > 0):
        raise SegmentError(f"mass must be a positive body mass in kg, got {mass}")
    notes: list[str] = []
    p = _markers_z_up(markers, body_markers, frame, cutoff, notes)

    def need(key: str) -> np.ndarray:
        if key not in p:
            part, role = key.split(".")
            name = body_markers.get(part, {}).get(role)
            raise SegmentError(f"body model: no marker for {part} {role} "
                               f"({name!r} is {'not set' if name is None else 'missing'})")
        return p[key]

    segments = _Segments()
    pelvis_r, width, lumbar, hips, pelvis_length = _pelvis(need, sex)
    segments.add("pelvis", "pelvis", pelvis_r, lumbar, pelvis_length)
    torso_r, cervical, from_trunk = _torso(need, lumbar, sex)
    segments.add("torso", "torso", torso_r, cervical, median_length(cervical, lumbar))
    ratio = HEAD_TO_TORSO[sex] if sex in SEXES else mean_entry(*HEAD_TO_TORSO.values())
    head_length = segments.lengths["torso"] * ratio
    segments.add("head", "head", torso_r, cervical, head_length)
    notes.append("head and neck estimated: no head markers; moves with the torso, "
                 f"length {head_length:.3f} m from the torso length")
    for side in SIDES:
        add_limbs(segments, side, need, lambda role, side=side: f"{side}.{role}" in p,
                  from_trunk, hips[side], pelvis_r[..., 2], width, widths or MedialWidths(), notes)
    masses, coms, inertias = _inertial_parameters(segments, mass, sex)
    return BodyModel(time=np.asarray(markers.time, float), masses=masses, coms=coms,
                     rotations=segments.rotations, inertias=inertias, notes=tuple(notes),
                     origins=segments.origins)


class _Segments:
    """Per key (``pelvis``, ``left_thigh``, ...): table segment ``names``, ``rotations``
    (F, 3, 3), ``origins`` (F, 3) [m] (proximal joint centre), ``lengths`` [m]."""

    def __init__(self):
        self.names, self.rotations, self.origins, self.lengths = {}, {}, {}, {}

    def add(self, key: str, segment: str, rotation, origin, length: float) -> None:
        self.names[key], self.rotations[key] = segment, rotation
        self.origins[key], self.lengths[key] = origin, length


def _pelvis(need, sex):
    """(rotation (F, 3, 3), inter-ASIS width ``w`` [m], lumbar joint centre (F, 3) [m],
    side -> hip joint centre (F, 3) [m], pelvis length [m]) of the ISB pelvis frame:
    z from the left to the right ASIS, y normal to the plane of the ASIS and the
    mid-PSIS, x = y x z; joint centres ``midASIS + w R a`` with ``a`` of
    :data:`PELVIS_JOINTS` (left hip: a_z mirrored); length
    ``w |(a_lumbar - a_hip)_xy|``, lumbar joint to the hips on the sagittal plane."""
    l_asis, r_asis = need("left.asis"), need("right.asis")
    mid_asis = 0.5 * (l_asis + r_asis)
    mid_psis = 0.5 * (need("left.psis") + need("right.psis"))
    z_p = unit(r_asis - l_asis)
    y_p = unit(np.cross(z_p, mid_asis - mid_psis))
    pelvis_r = np.stack([np.cross(y_p, z_p), y_p, z_p], axis=-1)
    width = median_length(l_asis, r_asis)
    hip_c, lumbar_c = (np.array(_param(PELVIS_JOINTS[j], sex)) for j in ("hip", "lumbar"))
    lumbar = mid_asis + width * np.einsum("tij,j->ti", pelvis_r, lumbar_c)
    hips = {s: mid_asis + width * np.einsum("tij,j->ti", pelvis_r, hip_c * _MIRROR[s]) for s in SIDES}
    return pelvis_r, width, lumbar, hips, width * float(np.hypot(*(lumbar_c - hip_c)[:2]))


def _torso(need, lumbar: np.ndarray, sex):
    """(rotation (F, 3, 3), cervical joint centre (F, 3) [m], ``from_trunk``) of the
    torso: y from the lumbar to the cervical joint centre, z normal to the trunk's
    sagittal plane (C7, jugular notch, lumbar joint), x = y x z. ``from_trunk(point,
    joint)`` = ``point + t k (cos a u + sin a v)`` [m], ``t = |SJN - C7|``, ``u`` along
    C7 -> SJN, ``v`` perpendicular and up, ``(k, a)`` of :data:`TRUNK_JOINTS`."""
    c7, sjn = need("trunk.c7"), need("trunk.jugular_notch")
    t_width = median_length(c7, sjn)
    u = unit(sjn - c7)
    z_t = unit(np.cross(u, c7 - lumbar))
    v = np.cross(z_t, u)

    def from_trunk(point, joint):
        k, angle = _param(TRUNK_JOINTS[joint], sex)
        a = np.radians(angle)
        return point + t_width * k * (np.cos(a) * u + np.sin(a) * v)

    cervical = from_trunk(c7, "cervical")
    y_t = unit(cervical - lumbar)
    x_t = unit(np.cross(y_t, z_t))
    return np.stack([x_t, y_t, np.cross(x_t, y_t)], axis=-1), cervical, from_trunk


def _inertial_parameters(segments: _Segments, mass: float, sex) -> tuple[dict, dict, dict]:
    """(masses [kg], CoMs (F, 3) [m], central inertias (3, 3) [kg m^2]) per segment
    from :data:`TABLES`: ``m_i = mass p_i / sum_j p_j`` (table mass fractions p
    renormalised), ``c_i = o_i + l_i R_i s_i`` (CoM ``s_i`` in % of the length ``l_i``,
    its z mirrored on the left), ``I_i = m_i diag((r_i l_i)^2)`` (radii of gyration r_i
    in % of the length; products of inertia neglected)."""
    names = segments.names
    fractions = {key: _param(TABLES[seg], sex)[0] for key, seg in names.items()}
    total = sum(fractions.values())
    masses, coms, inertias = {}, {}, {}
    for key, seg in names.items():
        _, com_pct, radii = _param(TABLES[seg], sex)
        length, rotation = segments.lengths[key], segments.rotations[key]
        offset = np.array(com_pct) / 100.0 * (_MIRROR["left"] if key.startswith("left") else 1.0)
        coms[key] = segments.origins[key] + length * np.einsum("tij,j->ti", rotation, offset)
        masses[key] = mass * fractions[key] / total
        inertias[key] = np.diag(masses[key] * (np.array(radii) / 100.0 * length) ** 2)
    for key, com in coms.items():
        if not np.isfinite(com).all():
            raise SegmentError(f"body model: segment {key} is undefined at frame "
                               f"{int(np.argmax(~np.isfinite(com).all(axis=1)))}")
    return masses, coms, inertias


@dataclass(frozen=True)
class BodyDemand:
    """The body's motion at chosen times: ``com`` (T, 3) m, ``com_acc`` (T, 3) m/s^2,
    ``angmom_rate`` (T, 3) N m (``Ldot_G``), ``mass`` kg, ``notes``."""

    com: np.ndarray
    com_acc: np.ndarray
    angmom_rate: np.ndarray
    mass: float
    notes: tuple = ()

    def force(self, gravity: float = 9.81) -> np.ndarray:
        """(T, 3) demand force ``m (c'' - g)`` [N]."""
        return self.mass * (self.com_acc + np.array([0.0, 0.0, gravity]))


def body_demand(model: BodyModel, times) -> BodyDemand:
    """CoM, its acceleration and ``Ldot_G`` of ``model`` at ``times`` [s] (inside the
    marker span): second derivative of a cubic spline through the CoM frames, first
    derivative of one through the angular momentum frames."""
    times = np.asarray(times, float)
    t = model.time
    if times.min() < t[0] - 1e-9 or times.max() > t[-1] + 1e-9:
        raise SegmentError(f"times [{times.min()}, {times.max()}] s leave the marker span "
                           f"[{t[0]}, {t[-1]}] s")
    com = CubicSpline(t, model.com)
    angmom = CubicSpline(t, model.angular_momentum())
    return BodyDemand(com=com(times), com_acc=com.derivative(2)(times),
                      angmom_rate=angmom.derivative()(times), mass=model.mass, notes=model.notes)
