"""Support-schedule parsing: events, double-support phases, roles, cut phases, errors."""

import numpy as np
import pytest

from grfdist.support_phases import ScheduleError, support_schedule

# contact 0 = L, 1 = R; 10 samples 0.1 s apart
#            0  1  2  3  4  5  6  7  8  9
LEFT = [1, 1, 1, 0, 0, 1, 1, 1, 1, 1]
RIGHT = [1, 0, 1, 1, 1, 1, 0, 0, 1, 1]
TIME = 0.1 * np.arange(10)


def _schedule(left=LEFT, right=RIGHT, time=TIME):
    return support_schedule(np.array([left, right], dtype=bool).T, time)


def test_phases_of_a_walking_mask_with_both_ends_cut():
    phases = _schedule().phases
    assert [(p.start, p.stop) for p in phases] == [(0, 1), (2, 3), (5, 6), (8, 10)]
    cut_start, first, second, cut_end = phases
    # sample 0: both down, R lifts at sample 1 -> R trails, L leads, heel strike unseen
    assert (cut_start.leading, cut_start.trailing) == (0, 1)
    assert cut_start.cut_start and not cut_start.cut_end
    assert cut_start.heel_strike is None and cut_start.toe_off == pytest.approx(0.1)
    assert cut_start.duration is None
    # R lands at sample 2 (L was down), L lifts at sample 3
    assert (first.leading, first.trailing) == (1, 0)
    assert first.heel_strike == pytest.approx(0.2) and first.toe_off == pytest.approx(0.3)
    assert first.duration == pytest.approx(0.1) and first.complete
    # L lands at 5, R lifts at 6
    assert (second.leading, second.trailing) == (0, 1)
    assert second.duration == pytest.approx(0.1)
    # R lands at 8, both still down at the last sample: toe off unseen
    assert (cut_end.leading, cut_end.trailing) == (1, 0)
    assert cut_end.heel_strike == pytest.approx(0.8) and cut_end.toe_off is None
    assert cut_end.cut_end and not cut_end.cut_start and cut_end.n_samples == 2
    assert all(p.consistent for p in phases)


def test_events_and_phase_index():
    schedule = _schedule()
    np.testing.assert_allclose(schedule.touchdown_times(0), [0.5])
    np.testing.assert_allclose(schedule.touchdown_times(1), [0.2, 0.8])
    np.testing.assert_allclose(schedule.liftoff_times(0), [0.3])
    np.testing.assert_allclose(schedule.liftoff_times(1), [0.1, 0.6])
    np.testing.assert_array_equal(schedule.phase_of_sample, [0, -1, 1, -1, -1, 2, -1, -1, 3, 3])


def test_all_double_support_has_unknown_roles():
    phases = _schedule([1] * 4, [1] * 4, TIME[:4]).phases
    assert len(phases) == 1
    (p,) = phases
    assert p.cut_start and p.cut_end
    assert (p.leading, p.trailing) == (-1, -1)
    assert p.heel_strike is None and p.toe_off is None


def test_no_double_support_gives_no_phase():
    schedule = _schedule([1, 1, 0, 0], [0, 0, 1, 1], TIME[:4])
    assert schedule.phases == ()
    np.testing.assert_array_equal(schedule.phase_of_sample, [-1] * 4)
    np.testing.assert_allclose(schedule.touchdown_times(1), [0.2])


def test_landing_foot_that_lifts_again_is_inconsistent_and_keeps_leading():
    # R in single support; L taps down at samples 2-3 and lifts again at 4
    (p,) = _schedule([0, 0, 1, 1, 0], [1, 1, 1, 1, 1], TIME[:5]).phases
    assert (p.start, p.stop) == (2, 4)
    assert not p.consistent
    assert (p.leading, p.trailing) == (0, 1)


def test_change_of_supporting_pair_splits_the_run():
    # three contacts: (0, 1) down, then (1, 2) down, then only 2
    support = np.array([[1, 1, 0], [1, 1, 0], [0, 1, 1], [0, 1, 1], [0, 0, 1]], bool)
    phases = support_schedule(support, TIME[:5]).phases
    assert [(p.start, p.stop, p.pair) for p in phases] == [(0, 2, (0, 1)), (2, 4, (1, 2))]
    # 0 -> 2 at sample 2 in one step: contact 2 lands, contact 0 lifts -> 2 leads over 1,
    # then 1 lifts at sample 4
    assert (phases[1].leading, phases[1].trailing) == (2, 1)
    assert phases[1].heel_strike == pytest.approx(0.2) and phases[1].toe_off == pytest.approx(0.4)
    assert (phases[0].leading, phases[0].trailing) == (1, 0)


def test_integer_mask_is_accepted():
    schedule = support_schedule(np.array([LEFT, RIGHT]).T, TIME)
    assert len(schedule.phases) == 4


@pytest.mark.parametrize("time, message", [
    (np.array([0.0, 0.1, 0.1, 0.3]), "increase strictly; it does not at sample 2"),
    (np.array([0.0, 0.2, 0.1, 0.3]), "at sample 2"),
    (np.array([0.0, np.nan, 0.2, 0.3]), "non-finite value at sample 1"),
    (np.array([0.0, 0.1, 0.2]), "shape"),
])
def test_bad_time_is_a_clear_error(time, message):
    with pytest.raises(ScheduleError, match=message):
        support_schedule(np.ones((4, 2), bool), time)


def test_bad_support_is_a_clear_error():
    with pytest.raises(ScheduleError, match="boolean"):
        support_schedule(np.array([[0, 2], [1, 1]]), [0.0, 0.1])
    with pytest.raises(ScheduleError, match="shape"):
        support_schedule(np.ones(3, bool), [0.0, 0.1, 0.2])
