"""The errors of grfdist.

:class:`GrfdistError` is the base of every exception grfdist defines, so one
``except GrfdistError`` catches whatever grfdist raised on purpose. Each error keeps
the builtin base it always had as well (``ProblemError`` is a ``ValueError``,
``RobotUnavailable`` an ``ImportError``, ``ContractViolation`` an ``AssertionError``
...), so code catching those still works.

The errors are defined next to the code that raises them; this module names them all
for discoverability (``grfdist.errors.ProblemError``) but imports a defining module
only when one of its names is first asked for, so ``import grfdist.errors`` stays
cheap.
"""

from __future__ import annotations

import importlib

__all__ = ["GrfdistError"]


class GrfdistError(Exception):
    """Base of every error grfdist raises on purpose (the message says what and why)."""


#: every grfdist error by name -> the module (under ``grfdist.``) that defines it
WHERE = {
    "CalibrationError": "experiment.params_file",
    "ConfigError": "experiment.loading",
    "ContractViolation": "testing",
    "DirectionError": "human.body.treadmill",
    "DistributorError": "online",
    "FootGeometryError": "human.body.feet",
    "FrameError": "human.recordings.lab_frames",
    "IKError": "motion.ik",
    "IKFrameError": "experiment.ik_frame",
    "InverseDynamicsError": "experiment.inverse_dynamics",
    "OutputError": "experiment.output",
    "ParameterError": "parameters",
    "PlanError": "motion.footsteps",
    "ProblemError": "problem",
    "ReaderError": "human.recordings.readers",
    "RegistryError": "plugins",
    "RobotModelError": "motion.robot",
    "RobotUnavailable": "motion.robot",
    "RunError": "experiment.results",
    "RunFailure": "experiment.results",
    "ScheduleError": "support_phases",
    "SegmentError": "human.body.segments",
    "SettingsError": "human.recordings.lab_presets",
    "SolverFailure": "qp.sessions",
    "StrategyError": "strategy",
    "SynchronyError": "human.body.synchrony",
    "TrialError": "human.validation.trial",
    "UnknownSolverError": "qp.backends",
    "ValidationError": "human.validation.specs",
    "RecordingFilesError": "human.recordings.trial_files",
}


def __getattr__(name: str):
    module = WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'grfdist.errors' has no attribute {name!r}")
    return getattr(importlib.import_module(f"grfdist.{module}"), name)


def __dir__() -> list[str]:
    return sorted([*globals(), *WHERE])
