"""The paper's foot spring, eq. (15): its three branches, the support threshold, the
foot-lift mapping, bad input."""

import numpy as np
import pytest

from grfdist.motion.springs import FootSpring


@pytest.fixture
def spring():
    return FootSpring(lower_foot_mass=0.1)


def test_paper_defaults():
    s = FootSpring()
    assert (s.stiffness, s.h_min, s.h_max) == (300.0, 0.039, 0.049)
    assert s.support_threshold == pytest.approx(3.0)  # R_min = 300 N/m x 0.01 m


def test_unloaded_branch(spring):
    np.testing.assert_array_equal(spring.reaction([0.049, 0.05, 0.2]), [0.0, 0.0, 0.0])


def test_spring_branch(spring):
    np.testing.assert_allclose(spring.reaction([0.048, 0.044, 0.0395]), [0.3, 1.5, 2.85])


def test_stop_branch_adds_the_lower_foot_weight(spring):
    h = np.array([0.039, 0.030, 0.045])
    load = np.array([20.0, 5.0, 0.0])  # the leg load matters only on the stop
    np.testing.assert_allclose(spring.reaction(h, leg_load=load), [20.0 + 0.981, 5.0 + 0.981, 1.2])
    with pytest.raises(ValueError, match="leg load"):
        spring.reaction(h)
    with pytest.raises(ValueError, match="below the spring's stop force"):
        spring.reaction([0.039], leg_load=[2.0])


def test_support_threshold(spring):
    h = np.array([0.030, 0.039, 0.0390001, 0.044, 0.049, 0.06])
    np.testing.assert_array_equal(spring.in_support(h), [True, True, False, False, False, False])
    soft = FootSpring(min_support_force=1.5)
    np.testing.assert_array_equal(soft.in_support(h), [True, True, True, True, False, False])


def test_lift_maps_to_the_spring_length(spring):
    np.testing.assert_allclose(spring.spring_length([0.0, 0.004, 0.02]), [0.039, 0.043, 0.059])
    np.testing.assert_array_equal(spring.support_from_lift([0.0, 1e-6, 0.02]), [True, False, False])
    with pytest.raises(ValueError, match="below the ground"):
        spring.spring_length([0.0, -0.01])


@pytest.mark.parametrize("kwargs, match", [
    (dict(stiffness=0.0), "stiffness"), (dict(h_min=0.05), "h_max"),
    (dict(lower_foot_mass=-1.0), "lower_foot_mass"), (dict(min_support_force=4.0), "min_support_force"),
])
def test_bad_spring(kwargs, match):
    with pytest.raises(ValueError, match=match):
        FootSpring(**kwargs)
