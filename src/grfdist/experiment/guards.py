"""Checks around building a generated motion: the memory a run would need, refused
before anything is generated when it exceeds the limit, and warnings when the demand
it produced is physically implausible for walking.

Memory estimate: ``samples x bytes per sample`` with ``samples = floor(duration / dt) + 1``
(the generators' own count, ``duration`` from the footstep plan) and

    bytes per sample = B_motion + S N (B_solution + B_table)

for ``S`` strategies and ``N`` contacts: ``B_motion`` = 4 kB (8 kB for the multibody
source: joint trajectories), ``B_solution`` = 0.6 kB (a solution's forces, CoPs, moments
and metrics), ``B_table`` = 0.6 kB (the long samples table, when ``output.samples`` and
the table is held in memory: a run kept in memory; a written run streams it to its file
in blocks), plus 64 B per sample of the preview window (``preview_time / dt``, the
preview gains).
Measured on the default experiment (all 9 strategies, 2 contacts, samples kept):
9.2 kB per sample against the 14.8 kB estimated, so the estimate errs on the large side.
The limit is ``limits.memory_gb`` of the config, else ``$GRFDIST_MEMORY_LIMIT_GB``, else
the memory available now (``MemAvailable`` of /proc/meminfo, or the free physical pages).

Plausibility (warnings, not errors: the numbers are still correct for the demand given):

- horizontal demand ``max |F_xy| > m g``: walking needs well under one body weight
  sideways or forwards (about 0.2 to 0.3 m g in human gait);
- ``|step_length| > 2 z_c``: a step longer than about the leg length, taken as twice the
  CoM height ``z_c``, is not a walk the point-mass model describes;
- peak normal demand ``F_z > 3 m g``: beyond the vertical loads of running.
"""

from __future__ import annotations

import os

import numpy as np

from ..motion.preview_gait import sample_count
from ..problem import Problem
from ..registry import available_strategies
from .loading import ConfigError
from .results import RunError

__all__ = ["MEMORY_ENV", "available_memory", "check_memory", "demand_warnings", "estimate_memory"]

MEMORY_ENV = "GRFDIST_MEMORY_LIMIT_GB"
_MOTION_BYTES = {"multibody": 8192}
_DEFAULT_MOTION_BYTES = 4096
_SOLUTION_BYTES = 600
_TABLE_BYTES = 600
_PREVIEW_BYTES = 64
_CONTACTS = {"quadruped": 4}


def available_memory() -> int | None:
    """Bytes of memory available now (Linux ``MemAvailable``; else free physical pages),
    None when the system does not say."""
    try:
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return None


def _expected_samples(motion) -> int | None:
    """Samples a motion section will produce: its ``expected_samples()`` when it has one,
    else ``floor(plan.duration / dt) + 1`` for sources with a footstep plan and a sampling
    period; None when the source says nothing (no estimate, no guard)."""
    if hasattr(motion, "expected_samples"):
        return int(motion.expected_samples())
    plan, dt = getattr(motion, "plan", None), getattr(motion, "dt", None)
    if plan is None or dt is None or not hasattr(plan, "duration"):
        return None
    return sample_count(plan, dt)


def estimate_memory(cfg, table_in_memory: bool = True) -> tuple[int, int, int] | None:
    """``(samples, bytes per sample, bytes)`` a generated-motion run of ``cfg`` needs
    (None when its motion source cannot tell its number of samples); ``table_in_memory``:
    the run holds its long samples table (False: a written run streams it)."""
    motion = cfg.motion
    samples = _expected_samples(motion)
    if samples is None:
        return None
    n_strategies = len(available_strategies()) if cfg.strategies == "all" else len(cfg.strategies)
    contacts = _CONTACTS.get(motion.source, 2)
    per_contact = _SOLUTION_BYTES + (_TABLE_BYTES if cfg.output.samples and table_in_memory else 0)
    per_sample = _MOTION_BYTES.get(motion.source, _DEFAULT_MOTION_BYTES) + n_strategies * contacts * per_contact
    preview_time = getattr(motion, "preview_time", None)
    preview = 0 if preview_time is None else int(np.ceil(preview_time / motion.dt)) * _PREVIEW_BYTES
    return samples, per_sample, samples * per_sample + preview


def _limit(cfg) -> tuple[float | None, str]:
    if cfg.limits.memory_gb is not None:
        return cfg.limits.memory_gb * 1e9, "limits.memory_gb"
    env = os.environ.get(MEMORY_ENV)
    if env:
        try:
            value = float(env)
        except ValueError:
            raise ConfigError(f"${MEMORY_ENV}: expected a number of GB, got {env!r}") from None
        if not np.isfinite(value) or value <= 0:
            raise ConfigError(f"${MEMORY_ENV}: expected a positive number of GB, got {env!r}")
        return value * 1e9, f"${MEMORY_ENV}"
    available = available_memory()
    return (None, "") if available is None else (float(available), "the memory available now")


def check_memory(cfg, parallel: int = 1, table_in_memory: bool = True) -> None:
    """Refuse (:class:`RunError`) a run whose estimated memory exceeds the limit;
    ``parallel`` runs of it at once (the workers of a sweep) count ``parallel`` times;
    ``table_in_memory`` as for :func:`estimate_memory`."""
    estimate = estimate_memory(cfg, table_in_memory)
    if estimate is None:
        return
    samples, per_sample, need = estimate
    need *= parallel
    limit, source = _limit(cfg)
    if limit is not None and need > limit:
        if parallel > 1:
            raise RunError(
                f"sweep: {parallel} points at once need about {need / 1e9:.3g} GB, above the limit of "
                f"{limit / 1e9:.3g} GB ({source}); lower sweep.jobs or set limits.memory_gb / ${MEMORY_ENV}")
        motion = cfg.motion
        plan = getattr(motion, "plan", None)
        where = (f" (duration {plan.duration:.4g} s / dt {motion.dt:g} s)"
                 if plan is not None and hasattr(motion, "dt") else "")
        preview = (f" and a preview of {motion.preview_time:g} s"
                   if getattr(motion, "preview_time", None) is not None else "")
        raise RunError(
            f"motion ({motion.source}): {samples:.4g} samples{where} x {per_sample / 1e3:.3g} kB"
            f"{preview}: {need / 1e9:.3g} GB estimated, above the limit of {limit / 1e9:.3g} GB "
            f"({source}); shorten the plan, raise dt, or set limits.memory_gb / ${MEMORY_ENV}")


def demand_warnings(problem: Problem, step_length: float | None = None,
                    com_height: float | None = None) -> list[str]:
    """Warnings about a physically implausible demand (module docstring), one line each."""
    notes = []
    weight = problem.weight
    if weight:
        horizontal = np.hypot(problem.force[:, 0], problem.force[:, 1])
        k = int(np.argmax(horizontal))
        if horizontal[k] > weight:
            notes.append(f"implausible motion: the horizontal demand reaches {horizontal[k] / weight:.3g} "
                         f"body weights at t = {problem.time[k]:.4g} s (walking needs well under 1)")
        k = int(np.argmax(problem.force[:, 2]))
        if problem.force[k, 2] > 3 * weight:
            notes.append(f"implausible motion: the normal demand reaches {problem.force[k, 2] / weight:.3g} "
                         f"body weights at t = {problem.time[k]:.4g} s (above 3)")
    if step_length is not None and com_height is not None and abs(step_length) > 2 * com_height:
        notes.append(f"implausible motion: step_length {step_length:g} m is longer than the leg "
                     f"(taken as 2 x CoM height = {2 * com_height:g} m)")
    return notes
