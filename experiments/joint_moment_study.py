"""Where a strategy's joint-moment error comes from, and how it holds on subjects it was
not fitted to (OpenSim's inverse dynamics; needs the ``opensim`` extra).

    # the components: a run of configs/human_joint_moments.yaml first
    grfdist run configs/human_joint_moments.yaml --set data.dir=DATA --out RUN
    python experiments/joint_moment_study.py components RUN [--strategy rocker_lever] [--demand plates]
    # held out by subject: rocker_lever (or rocker_anchored) fitted on five subjects, scored on the sixth
    python experiments/joint_moment_study.py loso --data DATA/schreiber2019 --out OUT [--strategy rocker_anchored]

``components``: the strategy's whole-trial loads of RUN with one component replaced by the
measured one in each variant (``shear``: the horizontal forces; ``vertical``; ``cop``; the
free ``torque``; ``shear+cop``), each through OpenSim's inverse dynamics over the trial's
coordinates; prints the sagittal RMSE [N m/kg] per joint and the mean over ankle, knee and
hip of both legs over the measured double support. ``loso``: for each subject, the
strategy fitted to the other subjects' trials (rocker_lever: ``fit_rocker``, plates'
support, CoP priors fitted to the vertical force and to the CoP; rocker_anchored:
``fit_contraction`` then ``fit_shear``, kinematic events), then
``configs/human_joint_moments.yaml`` run on that subject's trials with the fits; prints
the mean over the trials per demand source and phase.

Data: Schreiber C. & Moissenet F. (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = {"as_is": [], "shear": ["force_vx", "force_vz"], "vertical": ["force_vy"],
            "cop": ["force_px", "force_pz"], "torque": ["torque_y"],
            "shear+cop": ["force_vx", "force_vz", "force_px", "force_pz"]}
JOINTS = ("ankle_angle", "knee_angle", "hip_flexion")
LOADED = 20.0  # N: a plate carries its foot above this


def _double_support(measured: pd.DataFrame, time: np.ndarray) -> np.ndarray:
    at = np.clip(np.searchsorted(measured["time"].to_numpy(), time - 1e-9), 0, len(measured) - 1)
    return np.logical_and.reduce([measured[f"{s}_ground_force_vy"].to_numpy()[at] > LOADED for s in "lr"])


def components(run: Path, strategy: str, demand: str) -> pd.DataFrame:
    """Rows (trial, variant, joint, side, rmse [N m/kg]) over the measured double support."""
    from grfdist.experiment.inverse_dynamics import coordinates_range, inverse_dynamics
    from grfdist.human.recordings.readers import read_mot
    from grfdist.human.recordings.writers import write_mot

    config = yaml.safe_load((run / "config.yaml").read_text())
    data = Path(config["data"]["dir"])
    spec = config["data"]["inverse_dynamics"]
    masses = pd.read_csv(data / "anthropometrics.csv").set_index("subjectID")["mass"]
    folder, out = run / "inverse_dynamics" / demand, run / "components" / demand
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for measured_file in sorted(folder.glob("*_measured.mot")):
        trial = measured_file.name.removesuffix("_measured.mot")
        subject = trial.split("_")[0]
        measured, predicted = read_mot(measured_file), read_mot(folder / f"{trial}_{strategy}.mot")
        reference = read_mot(folder / f"{trial}_measured_id.sto")
        time = reference["time"].to_numpy()
        double = _double_support(measured, time)
        stem = f"{subject}/{trial}"
        model = data / spec["model"].format(subject=subject, stem=stem)
        coords = data / spec["coordinates"].format(subject=subject, stem=stem)
        for variant, columns in VARIANTS.items():
            table = predicted.copy()
            for side in "lr":
                for column in columns:
                    table[f"{side}_ground_{column}"] = measured[f"{side}_ground_{column}"]
            write_mot(out / f"{trial}_{variant}.mot", table)
            xml = (folder / f"{trial}_{strategy}.xml").read_text().replace(
                f"{trial}_{strategy}.mot", f"{trial}_{variant}.mot")
            (out / f"{trial}_{variant}.xml").write_text(xml)
            moments = inverse_dynamics(model, coords, out / f"{trial}_{variant}.xml", out,
                                       f"{trial}_{variant}_id", float(spec.get("lowpass_hz", 6.0)),
                                       coordinates_range(coords))
            for side in "lr":
                for joint in JOINTS:
                    column = f"{joint}_{side}_moment"
                    error = (np.interp(time, moments["time"], moments[column])
                             - reference[column].to_numpy()) / masses[int(subject)]
                    rows.append({"trial": trial, "variant": variant, "joint": joint, "side": side,
                                 "rmse": float(np.sqrt(np.mean(error[double] ** 2)))})
    return pd.DataFrame(rows)


def _fits(strategy: str, train: list) -> dict:
    """label -> params of ``strategy`` fitted to ``train``: rocker_lever's six parameters
    with the CoP priors fitted to the vertical force and to the CoP; rocker_anchored's
    ``cop_contraction`` and antero-posterior three (its speed gains as shipped)."""
    from grfdist.studies.fitting import fit_contraction, fit_rocker, fit_shear

    if strategy == "rocker_lever":
        return {"fit_vertical": fit_rocker(train), "fit_cop": fit_rocker(train, priors_to="cop")}
    contraction = fit_contraction(train, {}, strategy)
    return {"fit": dict(fit_shear(train, {"cop_contraction": contraction}, strategy),
                        cop_contraction=contraction)}


def loso(data: Path, out: Path, strategy: str = "rocker_lever") -> pd.DataFrame:
    """The joint-moment rows of every held-out subject's run with its fits (rocker_lever:
    the plates' support mask, as its shipped fit; rocker_anchored: kinematic events)."""
    from grfdist.human.validation import prepare

    prepared = prepare(data, oracle=strategy == "rocker_lever")
    base = yaml.safe_load((ROOT / "configs" / "human_joint_moments.yaml").read_text())
    tables = []
    for subject in sorted({p.trial.subject for p in prepared}):
        train = [p for p in prepared if p.trial.subject != subject]
        fits = _fits(strategy, train)
        print(subject, fits, flush=True)
        trials = sorted({p.trial.name for p in prepared if p.trial.subject == subject})
        config = dict(base, name=f"loso_{subject}",
                      data=dict(base["data"], dir=str(data), trials=[f"{subject}/{t}.trc" for t in trials]),
                      strategies=[{"name": strategy, "label": k, "params": v} for k, v in fits.items()])
        path = out / f"loso_{subject}.yaml"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(yaml.safe_dump(config))
        subprocess.run([sys.executable, "-m", "grfdist", "run", str(path), "--out", str(out / subject),
                        "--quiet"], check=True)
        tables.append(pd.read_csv(out / subject / "joint_moments.csv"))
    return pd.concat(tables, ignore_index=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="study", required=True)
    one = sub.add_parser("components")
    one.add_argument("run", type=Path)
    one.add_argument("--strategy", default="rocker_lever")
    one.add_argument("--demand", default="plates")
    two = sub.add_parser("loso")
    two.add_argument("--data", type=Path, required=True)
    two.add_argument("--out", type=Path, required=True)
    two.add_argument("--strategy", choices=("rocker_lever", "rocker_anchored"), default="rocker_lever")
    args = parser.parse_args(argv)
    if args.study == "components":
        table = components(args.run, args.strategy, args.demand)
        print(table.groupby(["variant", "joint"]).rmse.mean().unstack().round(4).to_string())
        print(table.groupby("variant").rmse.mean().round(4).to_string())
    else:
        table = loso(args.data, args.out, args.strategy)
        table.to_csv(args.out / "loso_joint_moments.csv", index=False)
        per_trial = table.groupby(["demand", "strategy", "phase", "trial"]).rmse_nm_kg.mean()
        print(per_trial.groupby(["demand", "strategy", "phase"]).mean().unstack().round(4).to_string())


if __name__ == "__main__":
    main()
