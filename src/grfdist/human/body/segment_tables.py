"""Body segment inertial parameters and joint-centre regressions of the 15-segment
model (:mod:`.segments`), per sex.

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

Joint centres: :data:`PELVIS_JOINTS` (Dumas & Wojtusch 2018), :data:`TRUNK_JOINTS`
(Dumas et al. 2007); the head's length without head markers: :data:`HEAD_TO_TORSO`
(how it is used: :mod:`.segments`; the width ratios that place a joint centre without its
medial marker are a laboratory setting, :mod:`.medial_widths`).

Joint-centre regressions: the cervical values of :mod:`.segments` agree with the
kineticstoolkit anthropometrics module (F. Chenier; Reed et al. 1999, the female ones in
a comment there); that module places the male shoulder at ``0.42, -67 deg`` instead, from
another source: unresolved without the primary table (on the shared data the choice moves
the double-support ZMP by 0.7 mm and the per-foot RMSE by at most 0.2 % BW). The pelvis
regressions (Reed et al. 1999 in the ISB pelvis frame, Dumas & Wojtusch 2018) could not
be checked: the public reproductions found give Reed's values in his own (ASIS-pubic
symphysis) frame.
"""

__all__ = ["HEAD_TO_TORSO", "PELVIS_JOINTS", "SEXES", "TABLES", "TRUNK_JOINTS", "mean_entry"]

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


def mean_entry(a, b):
    """The mean of two table entries (numbers, or nested tuples of numbers), entry by
    entry: the parameters of a subject of unknown sex."""
    if isinstance(a, (tuple, list)):
        return tuple(mean_entry(x, y) for x, y in zip(a, b))
    return 0.5 * (a + b)
