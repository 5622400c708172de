"""Where the per-foot error of the markers' demand comes from
(grfdist.studies.demand_study.split_error_sources) and the clocks side by side
(clock_comparison), on two recorded trials: the parts agree with the validation run,
the true-fraction split can never be worse than the total it splits, and a low-pass
near the plates' own bandwidth gives the plates' score back."""

import numpy as np
import pytest

from grfdist.studies.demand_study import CLOCKS, clock_comparison, split_error_sources
from grfdist.human.recordings.settings import LabSettings
from grfdist.human.validation import default_data_dir, evaluate, prepare
from grfdist.studies.fitting import fit_phase_prior

DATA = default_data_dir()
pytestmark = pytest.mark.skipif(DATA is None, reason="gait data folder not found (set GRFDIST_GAIT_DATA)")
TRIALS = ["schreiber2019/2014050/2014050_C5_05.trc", "schreiber2019/2015026/2015026_C4_04.trc"]


def _trials():
    return [DATA / t for t in TRIALS]


def test_error_sources_agree_with_the_runs_and_bound_the_total_split():
    settings = LabSettings(marker_lead="auto")
    table = split_error_sources(DATA, ["rocker_lever"], settings, trials=_trials()).set_index("trial")
    plates = evaluate(prepare(DATA, trials=_trials()), ["rocker_lever"]).validation
    markers = evaluate(prepare(DATA, trials=_trials(), demand="markers", settings=settings),
                       ["rocker_lever"]).validation
    for name, runs in (("plates", plates), ("markers", markers)):
        vertical = runs[runs.component == "vertical"].set_index("trial")["value"]
        np.testing.assert_allclose(table[f"{name}:rocker_lever"], vertical[table.index], rtol=1e-12)
    leads = markers[markers.component == "vertical"].set_index("trial")["marker_lead_ms"]
    np.testing.assert_allclose(table["lead_ms"], leads[table.index])
    assert table["ds_duration_s"].between(0.05, 0.2).all()  # the data's 0.07-0.16 s of double support
    # each foot gets its true share of the markers' total: never worse than the total itself
    assert (table["true_fractions"] > 0).all()
    assert (table["true_fractions"] <= table["total_vertical_ds"] + 1e-9).all()
    # removing the force error moves the ZMP closer; the 6 Hz low-pass costs the plates
    assert (table["zmp_ds_plates_force_mm"] < table["zmp_ds_mm"]).all()
    assert (table["plates_lowpass:rocker_lever"] > table["plates:rocker_lever"] + 1.0).all()


def test_a_low_pass_near_the_plates_bandwidth_gives_the_plates_score_back():
    table = split_error_sources(DATA, ["rocker_lever"], LabSettings(marker_cutoff=45.0),
                                trials=_trials()[:1]).iloc[0]
    assert table["zmp_ds_lowpass_mm"] < 5.0
    assert table["plates_lowpass:rocker_lever"] == pytest.approx(table["plates:rocker_lever"],
                                                                 abs=0.5)


def test_clocks_side_by_side_hold_each_clocks_leads_and_scores():
    second = DATA / "schreiber2019/2014050/2014050_C4_04.trc"  # a trial to calibrate on
    scores, leads = clock_comparison(DATA, [0.0, 0.015], ["rocker_lever"], trials=_trials() + [second])
    assert list(scores["clock"]) == list(CLOCKS)
    leads = leads.set_index("trial")
    # subject: the other trial's auto lead; 2015026 has no other trial and scores NaN
    assert leads.loc["2014050_C5_05", "subject [ms]"] == pytest.approx(leads.loc["2014050_C4_04", "auto [ms]"])
    assert leads.loc["2014050_C4_04", "subject [ms]"] == pytest.approx(leads.loc["2014050_C5_05", "auto [ms]"])
    assert np.isnan(leads.loc["2015026_C4_04", "subject [ms]"])
    assert (leads["lead 0 [ms]"] == 0.0).all()
    # each subject's fixed lead is the one the other subject prefers
    assert set(leads["held-out fixed lead [ms]"]) <= {0.0, 15.0}
    auto = leads["auto [ms]"]
    assert 14.0 < auto["2014050_C5_05"] < 24.0 and -2.0 < auto["2015026_C4_04"] < 7.0
    by = scores.set_index("clock")
    assert by.loc["auto", "total_vertical_rmse_bw"] < by.loc["lead 0", "total_vertical_rmse_bw"]
    zero = evaluate(prepare(DATA, trials=_trials() + [second], demand="markers"),
                    ["rocker_lever"]).validation
    zero = zero[zero.component == "vertical"]
    assert by.loc["lead 0", "vertical_rmse_bw"] == pytest.approx(zero["value"].mean(), rel=1e-12)


def test_a_held_out_subjects_cut_off_is_the_one_the_other_subject_scores_best():
    from grfdist.studies.demand_study import leave_one_subject_out_cutoff
    cutoffs = [4.0, 15.0]
    loso = leave_one_subject_out_cutoff(DATA, cutoffs, ["rocker_lever"], trials=_trials())
    total = {}
    for cutoff in cutoffs:
        rows = evaluate(prepare(DATA, trials=_trials(), demand="markers",
                                settings=LabSettings(marker_cutoff=cutoff)),
                        ["rocker_lever"]).validation
        total[cutoff] = rows[rows.component == "vertical"].set_index("subject")
    chosen = loso.set_index("subject")
    for held, other in (("2014050", "2015026"), ("2015026", "2014050")):
        best = min(cutoffs, key=lambda c: total[c].loc[other, "total_vertical_rmse_bw"])
        assert chosen.loc[held, "cutoff_hz"] == best
        assert chosen.loc[held, "vertical_rmse_bw"] == pytest.approx(
            total[best].loc[held, "value"], rel=1e-12)


PHASE_GRID = {"phase_weight": [0.2, 0.4, 0.6], "phase_start": [0.2, 0.3], "phase_end": [0.8, 0.9]}


def _case_key(case):
    return case.trial.name, case.window


def _same_case(fitted, prepared) -> None:
    """``fitted`` (a window a fit was given) is ``prepared`` (the same window prepared
    here): the same trial, clock and demand, Problem and plates."""
    assert (fitted.trial.name, fitted.demand, fitted.marker_lead, fitted.window) == (
        prepared.trial.name, prepared.demand, prepared.marker_lead, prepared.window)
    np.testing.assert_array_equal(fitted.index, prepared.index)
    np.testing.assert_array_equal(fitted.scored_mask, prepared.scored_mask)
    for name in ("force", "moment", "contact_positions", "support"):
        np.testing.assert_array_equal(getattr(fitted.problem, name), getattr(prepared.problem, name))
    np.testing.assert_array_equal(fitted.trial.measured.forces, prepared.trial.measured.forces)


@pytest.mark.parametrize("which", ["rocker", "phase prior"])
def test_fits_to_the_markers_hold_each_subject_out_of_its_own_fit(which, monkeypatch):
    """rocker_lever's parameters, or its phase prior alone: each fold's parameters are
    the fit to the other subject, and its score that fit on the held-out trials.
    rocker_lever's fit is deterministic in its trials and costs seconds per call, so the
    folds' fits are recorded as they run and each is checked to have been given exactly
    the other subject's trials as prepared here (the phase prior's folds choose among
    rows scored once, so its fit is simply repeated)."""
    from grfdist.studies.demand_study import phase_prior_fitted_to_markers, rocker_fitted_to_markers
    import grfdist.studies.fitting as fitting
    settings = LabSettings(marker_lead="auto")
    fits = []
    if which == "rocker":
        fit_rocker = fitting.fit_rocker

        def recorded(train):
            fits.append((list(train), fit_rocker(train)))
            return fits[-1][1]
        monkeypatch.setattr(fitting, "fit_rocker", recorded)
        table = rocker_fitted_to_markers(DATA, settings, trials=_trials())
    else:
        table = phase_prior_fitted_to_markers(DATA, settings, trials=_trials(), grid=PHASE_GRID)
    table = table.set_index("held_out")
    assert list(table.in_sample) == [False, False, True]
    prepared = prepare(DATA, trials=_trials(), demand="markers", settings=settings)
    for held_out in ("2014050", "2015026"):
        train = [p for p in prepared if p.trial.subject != held_out]
        test = [p for p in prepared if p.trial.subject == held_out]
        if which == "rocker":
            (given, params), = [(g, f) for g, f in fits
                                if sorted(p.trial.name for p in g) == sorted(p.trial.name for p in train)]
            assert len(given) == len(train)
            for fitted, case in zip(sorted(given, key=_case_key), sorted(train, key=_case_key)):
                _same_case(fitted, case)
        else:
            params = fit_phase_prior(train, grid=PHASE_GRID)
        assert {k: table.loc[held_out, k] for k in params} == params
        scored = evaluate(test, [("rocker_lever", params)]).validation
        assert table.loc[held_out, "vertical"] == pytest.approx(
            scored[scored.component == "vertical"]["value"].mean(), rel=1e-12)
    if which == "rocker":  # two folds and the in-sample fit, on every trial
        assert len(fits) == 3 and sorted(p.trial.name for p in fits[2][0]) == sorted(
            p.trial.name for p in prepared)
