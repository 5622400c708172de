"""Point-mass vs multibody demand of a ~10 s LIPM walk, on the parametric biped and on Talos.

For each robot: a LIPM walk (ZMP preview control) sized for the robot, at the robot's
mass; the robot tracks it (inverse kinematics); pinocchio's centroidal dynamics of the
joint motion give c, c'' and Ldot_G. Printed: IK error and iterations, wall times, the
demand gap (force, moment about the CoM, ZMP shift; RMS and max), and every registered
strategy run on the multibody Problem (status counts, max equilibrium residual).

    .venv/bin/python experiments/multibody_demand_gap.py [--no-strategies] [--dt 0.005]
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

import grfdist
from grfdist.motion.biped_model import build_biped
from grfdist.motion.footsteps import FootstepPlan
from grfdist.motion.lipm import SMALL_BIPED, TALOS, TALOS_PLAN, lipm_walk
from grfdist.motion.multibody import demand_gap, multibody_gait
from grfdist.motion.robot import load_talos, talos_available


def cases():
    biped = build_biped()
    yield ("biped", biped,
           FootstepPlan(n_steps=10),  # the small biped's 5 cm steps, 0.6 s + 0.2 s: 10.2 s
           dataclasses.replace(SMALL_BIPED, mass=biped.mass))
    if talos_available():
        talos = load_talos()
        yield "talos", talos, TALOS_PLAN, dataclasses.replace(TALOS, mass=talos.mass)  # 9.8 s
    else:
        print("talos: skipped (example-robot-data not installed)")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt", type=float, default=0.005, help="sampling period [s]")
    parser.add_argument("--no-strategies", action="store_true", help="skip running the strategies")
    args = parser.parse_args()
    for label, robot, plan, body in cases():
        start = time.perf_counter()
        gait = lipm_walk(plan, body, dt=args.dt)
        t_lipm = time.perf_counter() - start
        start = time.perf_counter()
        mb = multibody_gait(gait, robot)
        t_mb = time.perf_counter() - start
        ik = mb.info["ik"]
        contact = gait.info["contact"]
        point_mass, multibody = gait.to_problem(**contact), mb.to_problem(**contact)
        gap = demand_gap(point_mass, multibody)
        w = gap.weight
        print(f"\n== {label}: {robot.mass:.3f} kg, {gait.time[-1]:.2f} s walk, {gait.time.size} samples "
              f"(dt {args.dt} s), CoM height {body.com_height} m")
        print(f"time: LIPM {t_lipm:.3f} s, multibody (IK + differences + centroidal) {t_mb:.3f} s "
              f"= {1e3 * t_mb / gait.time.size:.3f} ms/sample")
        print(f"IK: max position error {ik.max_position_error:.2e} m, max orientation error "
              f"{ik.max_orientation_error:.2e} rad, iterations mean {ik.iterations.mean():.2f} "
              f"max {ik.iterations.max()} (first sample {ik.iterations[0]}), converged "
              f"{ik.converged.all()}, joint limits respected {ik.within_limits.all()}")
        ldot = np.abs(mb.angmom_rate).max(axis=0)
        print(f"Ldot_G max |x|,|y|,|z| = {ldot[0]:.4f}, {ldot[1]:.4f}, {ldot[2]:.4f} N m; "
              f"c'' gap (interior) max {np.abs(mb.com_acc - gait.com_acc)[1:-1].max():.2e} m/s^2")
        print(f"gap force : RMS {gap.force_rms:.4f} N  max {gap.force_max:.4f} N (sample {gap.force_worst}) "
              f"= {100 * gap.force_max / w:.3f} % of m g")
        print(f"gap moment: RMS {gap.moment_rms:.4f} N m  max {gap.moment_max:.4f} N m (t = "
              f"{gait.time[gap.moment_worst]:.3f} s) = {100 * gap.moment_max / w:.3f} % of m g x 1 m")
        print(f"gap ZMP   : RMS {1e3 * gap.zmp_rms:.2f} mm  max {1e3 * gap.zmp_max:.2f} mm "
              f"(sole half-width {1e3 * body.sole_half_width:.0f} mm)")
        if args.no_strategies:
            continue
        for name in grfdist.available_strategies():
            start = time.perf_counter()
            solution = grfdist.solve(multibody, name)
            elapsed = time.perf_counter() - start
            residual = np.abs(grfdist.equilibrium_residual(multibody, solution))
            codes, counts = np.unique(np.asarray(solution.status), return_counts=True)
            status = ", ".join(f"{grfdist.Status(c).name.lower()} {n}" for c, n in zip(codes, counts))
            print(f"  {name:20s} {elapsed:7.3f} s  residual force {residual[:, :3].max() / w:.1e} m g, "
                  f"moment {residual[:, 3:].max() / w:.1e} m g m  [{status}]")


if __name__ == "__main__":
    main()
