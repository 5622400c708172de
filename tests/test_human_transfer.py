"""The transfer study's synthetic toe marker and copied trials (grfdist.studies.transfer)."""

import numpy as np

from grfdist.human.recordings.lab_frames import frame_matrix
from grfdist.human.recordings.settings import LabSettings
from grfdist.studies.transfer import toe_tip


def test_synthetic_toe_lies_ahead_of_the_second_head_at_its_height():
    r = frame_matrix(LabSettings().frame)  # the files' frame (Y up) -> z up
    heel_up = np.array([[0.0, 0.0, 0.02]])
    second_up = np.array([[0.18, 0.01, 0.02]])
    toe_up = toe_tip(heel_up @ r, second_up @ r) @ r.T  # back to z up
    along = second_up - heel_up
    ahead = toe_up - second_up
    assert np.allclose(np.cross(along[0, :2], ahead[0, :2]), 0.0, atol=1e-12)  # on the long axis
    assert np.isclose(np.linalg.norm(ahead[0, :2]), 0.35 * np.linalg.norm(along[0, :2]))
    assert np.isclose(toe_up[0, 2], second_up[0, 2])  # flat toes
