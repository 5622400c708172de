"""Whole-body centre of mass and rate of angular momentum from markers (a 15-segment model).

The demand of a walking trial without force plates: ``F = m (c'' - g)`` and
``Ldot_G = d/dt sum_i [m_i (c_i - G) x (c_i' - G') + R_i I_i R_i^T w_i]`` over the
segments i (mass m_i, centre of mass c_i, rotation R_i with columns the segment axes,
central inertia I_i in the segment frame, angular velocity w_i with
``[w_i]x = R_i' R_i^T``), with ``G = sum_i m_i c_i / m``.

Segment inertial parameters: Dumas, Cheze & Verriest (2007), *Adjustments to
McConville et al. and Young et al. body segment inertial parameters*, J Biomech
40:543-553, in the tables of Dumas & Wojtusch (2018), *Estimation of the body segment
inertial parameters for the rigid body biomechanical models used in motion analysis*
(Handbook of Human Motion, Springer), tables 1 and 4-10; the single trunk segment
(thorax and abdomen together) of Dumas et al. (2007), table 2. Per segment and sex:
mass [% body mass], CoM position [% segment length] in the segment coordinate system
(SCS: x anterior, y proximal/superior, z to the right; origin at the proximal joint
centre), radii of gyration r about the SCS axes through the CoM [% length]
(:data:`TABLES`; torso: Dumas et al. 2007 table 2, the others Dumas & Wojtusch 2018):

    ==========  ======  =====================  ===============  ======  =====================  ===============
    segment     male %  male CoM x, y, z       male r x, y, z   fem. %  female CoM x, y, z     female r x, y, z
    ==========  ======  =====================  ===============  ======  =====================  ===============
    head        6.7     2, 53.4, 0.1           28, 21, 30       6.7     0.8, 55.9, -0.1        30, 24, 31
    torso       33.3    -3.6, -42, -0.2        27, 25, 28       30.4    -1.6, -43.6, -0.6      29, 27, 29
    pelvis      14.2    -0.2, -28.2, -0.6      102, 106, 96     14.7    -7.2, -22.8, 0.2       95, 105, 82
    arm         2.4     1.8, -48.2, -3.1       29, 13, 30       2.3     -5.5, -50, -3.3        30, 15, 30
    forearm     1.7     -1.3, -41.7, 1.1       28, 11, 28       1.4     2.1, -41.1, 1.9        27, 14, 25
    hand        0.6     8.2, -83.9, 7.5        61, 38, 56       0.5     7.7, -76.8, 4.8        64, 43, 59
    thigh       12.3    -4.1, -42.9, 3.3       29, 15, 30       14.6    -7.7, -37.7, 0.8       31, 19, 32
    shank       4.8     -4.8, -41, 0.7         28, 10, 28       4.5     -4.9, -40.4, 3.1       28, 10, 28
    foot        1.2     50.2, -19.9, 3.4       22, 49, 48       1       38.2, -30.9, 5.5       24, 50, 50
    ==========  ======  =====================  ===============  ======  =====================  ===============

Where the values were checked (no value needed changing): every entry but the torso
matches, for both sexes, a public Python transcription of the Dumas & Wojtusch (2018)
tables (a ``dumas(weight, length_segment, sexe, segment_name)`` function with the
thorax and abdomen apart: male 30.4 % + 2.9 %, female 26.3 % + 4.1 %, which add up
to the single torso's 33.3 % and 30.4 %); the torso's mass, CoM and radii match the
Dumas et al. (2007) values in J. Wojtusch's HuMoD subject-parameter script
(github.com/wojtusch/HuMoD, ``SubjectParameterEstimation.m``). That script's 2007
values of the head, pelvis, arm, hand and foot differ from the table above because
the 2007 segment frames differ (e.g. the 2007 foot's x axis runs from the ankle centre
to the metatarsal heads, the 2018 one, used here, from the calcaneus; the hand here
ends at the metacarpal heads); the values follow the frames built below.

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
  ``0.33, -11 deg`` / ``0.36, -5 deg`` (Dumas et al. 2007). The cervical values agree
  with the kineticstoolkit anthropometrics module (F. Chenier; Reed et al. 1999, the
  female ones in a comment there); that module places the male shoulder at
  ``0.42, -67 deg`` instead, from another source: unresolved without the primary
  table (on the shared data the choice moves the double-support ZMP by 0.7 mm and the
  per-foot RMSE by at most 0.2 % BW). The pelvis regressions (Reed et al. 1999 in the
  ISB pelvis frame, Dumas & Wojtusch 2018) could not be checked: the public
  reproductions found give Reed's values in his own (ASIS-pubic symphysis) frame;
- head and neck (no head markers in the shared laboratory): an estimate, the head's
  SCS is the torso's (the head moves with the trunk), its length the torso length
  times the table's reference ratio (278 / 477 male, 243 / 429 female);
- arm, forearm, hand: elbow centre = mid-epicondyles, wrist centre = mid-styloids,
  hand length to the midpoint of the 2nd and 5th metacarpal heads;
- thigh, shank: knee centre = mid-epicondyles, ankle centre = mid-malleoli; without a
  medial malleolus marker the ankle centre is the lateral malleolus moved medially by
  half of 0.71 times the knee's epicondyle width (0.71: median malleolar / epicondylar
  marker width of the ten trials of the shared data that have both), along the knee's
  lateral-to-medial direction made perpendicular to the shank; without a medial
  epicondyle marker the knee centre is the lateral epicondyle moved medially (along
  the pelvis's z axis made perpendicular to the thigh) by half of 0.52 times the
  inter-ASIS width (the median ratio of the shared data's twenty legs with both);
- foot: ankle centre to the midpoint of the 1st and 5th metatarsal heads; x from the
  calcaneus to that midpoint, y normal to the plane of the three markers.

Filtering: every marker is low-pass filtered with a zero-lag Butterworth filter
(second order, run forward and backward with :func:`scipy.signal.filtfilt`, so fourth
order in effect, -6 dB at the cut-off) before anything is differentiated; velocities
and accelerations are derivatives of cubic splines through the filtered frames.
filtfilt pads each end with its odd extension of 9 frames; on the shared data longer
(30, 60 frames) or even / constant padding changes no double-support score by more
than 0.01 % BW or 0.1 mm (the scored windows start at least 0.12 s into the recording).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import butter, filtfilt

from ..recordings.lab_frames import to_z_up
from ..recordings.readers import MarkerData
from ...errors import GrfdistError

__all__ = ["BodyDemand", "BodyModel", "SegmentError", "TABLES", "body_demand", "body_model", "low_pass"]

SEXES = ("male", "female")

#: segment -> sex -> (mass %, CoM (x, y, z) % length, radii of gyration (x, y, z) % length)
TABLES: dict = {
    "head": {"male": (6.7, (2.0, 53.4, 0.1), (28, 21, 30)),
             "female": (6.7, (0.8, 55.9, -0.1), (30, 24, 31))},
    "torso": {"male": (33.3, (-3.6, -42.0, -0.2), (27, 25, 28)),
              "female": (30.4, (-1.6, -43.6, -0.6), (29, 27, 29))},
    "pelvis": {"male": (14.2, (-0.2, -28.2, -0.6), (102, 106, 96)),
               "female": (14.7, (-7.2, -22.8, 0.2), (95, 105, 82))},
    "arm": {"male": (2.4, (1.8, -48.2, -3.1), (29, 13, 30)),
            "female": (2.3, (-5.5, -50.0, -3.3), (30, 15, 30))},
    "forearm": {"male": (1.7, (-1.3, -41.7, 1.1), (28, 11, 28)),
                "female": (1.4, (2.1, -41.1, 1.9), (27, 14, 25))},
    "hand": {"male": (0.6, (8.2, -83.9, 7.5), (61, 38, 56)),
             "female": (0.5, (7.7, -76.8, 4.8), (64, 43, 59))},
    "thigh": {"male": (12.3, (-4.1, -42.9, 3.3), (29, 15, 30)),
              "female": (14.6, (-7.7, -37.7, 0.8), (31, 19, 32))},
    "shank": {"male": (4.8, (-4.8, -41.0, 0.7), (28, 10, 28)),
              "female": (4.5, (-4.9, -40.4, 3.1), (28, 10, 28))},
    "foot": {"male": (1.2, (50.2, -19.9, 3.4), (22, 49, 48)),
             "female": (1.0, (38.2, -30.9, 5.5), (24, 50, 50))},
}
#: joint centres in the pelvis frame [inter-ASIS widths from midASIS] (right hip; left: -z)
PELVIS_JOINTS = {"hip": {"male": (-0.095, -0.370, 0.361), "female": (-0.139, -0.336, 0.372)},
                 "lumbar": {"male": (-0.335, -0.032, 0.0), "female": (-0.340, 0.049, 0.0)}}
#: (k, angle deg) of the cervical and shoulder joint centres from C7 and the acromion
TRUNK_JOINTS = {"cervical": {"male": (0.55, 8.0), "female": (0.53, 14.0)},
                "shoulder": {"male": (0.33, -11.0), "female": (0.36, -5.0)}}
#: reference lengths [mm] of head and torso (head length = torso length x their ratio)
HEAD_TO_TORSO = {"male": 278.0 / 477.0, "female": 243.0 / 429.0}
#: malleolar / epicondylar marker width (median of the shared data's ten trials with both)
ANKLE_TO_KNEE_WIDTH = 0.71
#: epicondylar marker width / inter-ASIS width (median of the shared data's 20 legs with both)
KNEE_TO_PELVIS_WIDTH = 0.52

SIDES = ("left", "right")
LIMB_SEGMENTS = ("arm", "forearm", "hand", "thigh", "shank", "foot")


class SegmentError(GrfdistError, ValueError):
    """Markers that do not define the body model; the message names the marker."""


def _param(table: Mapping, sex: str | None):
    """The male or female entry, or their mean for an unknown sex."""
    if sex is None:
        return _mean(table["male"], table["female"])
    if sex not in SEXES:
        raise SegmentError(f"sex must be 'male', 'female' or None, got {sex!r}")
    return table[sex]


def _mean(a, b):
    if isinstance(a, (tuple, list)):
        return tuple(_mean(x, y) for x, y in zip(a, b))
    return 0.5 * (a + b)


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


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _frame_from_yz(y: np.ndarray, z_hint: np.ndarray) -> np.ndarray:
    """(T, 3, 3) rotations with columns x, y, z: y along ``y``, z the part of
    ``z_hint`` perpendicular to it, x = y x z."""
    y = _unit(y)
    z = _unit(_perpendicular(z_hint, y))
    return np.stack([np.cross(y, z), y, z], axis=-1)


def _perpendicular(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """The part of ``v`` perpendicular to the unit vectors ``axis`` (both (T, 3))."""
    return v - (v * axis).sum(axis=1, keepdims=True) * axis


def _length(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.median(np.linalg.norm(a - b, axis=1)))


@dataclass(frozen=True)
class BodyModel:
    """The segments at the marker frames: ``time`` (F,) s; per segment name (``pelvis``,
    ``torso``, ``head``, ``left_thigh``, ...): ``masses`` [kg], ``coms`` (F, 3) m,
    ``rotations`` (F, 3, 3) (columns: segment x, y, z in grfdist's frame),
    ``inertias`` (3, 3) kg m^2 central inertia in the segment frame; ``notes`` the
    estimates taken."""

    time: np.ndarray
    masses: dict
    coms: dict
    rotations: dict
    inertias: dict
    notes: tuple = ()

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
               sex: str | None = None, cutoff: float | None = 6.0) -> BodyModel:
    """The 15-segment model of a subject of ``mass`` [kg] and ``sex`` ('male',
    'female', None: mean tables) from ``markers`` (laboratory ``frame``, see
    :mod:`.frames`); ``body_markers`` maps parts and roles to marker names
    (:attr:`LabSettings.body_markers`); ``cutoff`` [Hz] of the low-pass (None: none)."""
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

    coms, rotations, lengths, names = {}, {}, {}, {}
    # pelvis, hips, lumbar joint
    l_asis, r_asis = need("left.asis"), need("right.asis")
    mid_asis = 0.5 * (l_asis + r_asis)
    mid_psis = 0.5 * (need("left.psis") + need("right.psis"))
    z_p = _unit(r_asis - l_asis)
    y_p = _unit(np.cross(z_p, mid_asis - mid_psis))
    pelvis_r = np.stack([np.cross(y_p, z_p), y_p, z_p], axis=-1)
    width = _length(l_asis, r_asis)
    hip_c, lumbar_c = (np.array(_param(PELVIS_JOINTS[j], sex)) for j in ("hip", "lumbar"))
    mirror = {"left": np.array([1.0, 1.0, -1.0]), "right": np.ones(3)}
    lumbar = mid_asis + width * np.einsum("tij,j->ti", pelvis_r, lumbar_c)
    hips = {s: mid_asis + width * np.einsum("tij,j->ti", pelvis_r, hip_c * mirror[s]) for s in SIDES}
    rotations["pelvis"], names["pelvis"] = pelvis_r, "pelvis"
    lengths["pelvis"] = width * float(np.hypot(*(lumbar_c - hip_c)[:2]))
    origins = {"pelvis": lumbar}

    # torso, cervical and shoulder joints
    c7, sjn = need("trunk.c7"), need("trunk.jugular_notch")
    t_width = _length(c7, sjn)
    u = _unit(sjn - c7)
    z_t = _unit(np.cross(u, c7 - lumbar))
    v = np.cross(z_t, u)

    def from_trunk(point, joint):
        k, angle = _param(TRUNK_JOINTS[joint], sex)
        a = np.radians(angle)
        return point + t_width * k * (np.cos(a) * u + np.sin(a) * v)

    cervical = from_trunk(c7, "cervical")
    y_t = _unit(cervical - lumbar)
    x_t = _unit(np.cross(y_t, z_t))
    rotations["torso"] = np.stack([x_t, y_t, np.cross(x_t, y_t)], axis=-1)
    origins["torso"], lengths["torso"] = cervical, _length(cervical, lumbar)
    rotations["head"], origins["head"] = rotations["torso"], cervical
    ratio = HEAD_TO_TORSO[sex] if sex in SEXES else _mean(*HEAD_TO_TORSO.values())
    lengths["head"] = lengths["torso"] * ratio
    notes.append("head and neck estimated: no head markers; moves with the torso, "
                 f"length {lengths['head']:.3f} m from the torso length")
    names.update(torso="torso", head="head")

    for side in SIDES:
        right = 1.0 if side == "right" else -1.0
        q = lambda role: need(f"{side}.{role}")  # noqa: E731
        shoulder = from_trunk(q("acromion"), "shoulder")
        elbow = 0.5 * (q("elbow_lateral") + q("elbow_medial"))
        wrist = 0.5 * (q("wrist_radial") + q("wrist_ulnar"))
        knuckles = 0.5 * (q("mc2") + q("mc5"))
        knee_lat = q("knee_lateral")
        if f"{side}.knee_medial" in p:
            knee_width = _length(knee_lat, q("knee_medial"))
            knee_medial = _unit(q("knee_medial") - knee_lat)
            knee = 0.5 * (knee_lat + q("knee_medial"))
        else:
            knee_width = KNEE_TO_PELVIS_WIDTH * width
            thigh_axis = _unit(hips[side] - knee_lat)
            knee_medial = _unit(_perpendicular(-right * z_p, thigh_axis))
            knee = knee_lat + 0.5 * knee_width * knee_medial
            notes.append(f"{side} knee centre estimated: no medial epicondyle marker; lateral "
                         f"epicondyle moved {500 * knee_width:.0f} mm medially")
        if f"{side}.ankle_medial" in p:
            ankle = 0.5 * (q("ankle_lateral") + q("ankle_medial"))
            malleoli = right * (q("ankle_lateral") - q("ankle_medial"))
        else:
            lateral = q("ankle_lateral")
            medial = _unit(_perpendicular(knee_medial, _unit(knee - lateral)))
            half = 0.5 * ANKLE_TO_KNEE_WIDTH * knee_width
            ankle = lateral + half * medial
            malleoli = -right * medial
            notes.append(f"{side} ankle centre estimated: no medial malleolus marker; lateral "
                         f"malleolus moved {1000 * half:.0f} mm medially")
        metatarsals = 0.5 * (q("mt1") + q("mt5"))
        limbs = {
            "arm": (shoulder, elbow, right * (q("elbow_lateral") - q("elbow_medial"))),
            "forearm": (elbow, wrist, right * (q("wrist_radial") - q("wrist_ulnar"))),
            "hand": (wrist, knuckles, right * (q("mc2") - q("mc5"))),
            "thigh": (hips[side], knee, -right * knee_medial),
            "shank": (knee, ankle, malleoli),
        }
        for seg, (prox, dist, z_hint) in limbs.items():
            key = f"{side}_{seg}"
            rotations[key] = _frame_from_yz(prox - dist, z_hint)
            origins[key], lengths[key], names[key] = prox, _length(prox, dist), seg
        forward = metatarsals - q("heel")
        z_hint = right * (q("mt5") - q("mt1"))
        y_f = _unit(np.cross(z_hint, forward))
        x_f = _unit(np.cross(y_f, z_hint))
        key = f"{side}_foot"
        rotations[key] = np.stack([x_f, y_f, np.cross(x_f, y_f)], axis=-1)
        origins[key], lengths[key], names[key] = ankle, _length(ankle, metatarsals), "foot"

    fractions = {key: _param(TABLES[seg], sex)[0] for key, seg in names.items()}
    total = sum(fractions.values())
    masses, inertias = {}, {}
    for key, seg in names.items():
        _, com_pct, radii = _param(TABLES[seg], sex)
        offset = np.array(com_pct) / 100.0 * (mirror["left"] if key.startswith("left") else 1.0)
        coms[key] = origins[key] + lengths[key] * np.einsum("tij,j->ti", rotations[key], offset)
        masses[key] = mass * fractions[key] / total
        inertias[key] = np.diag(masses[key] * (np.array(radii) / 100.0 * lengths[key]) ** 2)
    for key, com in coms.items():
        if not np.isfinite(com).all():
            raise SegmentError(f"body model: segment {key} is undefined at frame "
                               f"{int(np.argmax(~np.isfinite(com).all(axis=1)))}")
    return BodyModel(time=np.asarray(markers.time, float), masses=masses, coms=coms,
                     rotations=rotations, inertias=inertias, notes=tuple(notes))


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
