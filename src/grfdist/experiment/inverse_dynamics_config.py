"""``data.inverse_dynamics`` of a recorded run: the files OpenSim's inverse dynamics needs
per trial, and the demand sources whose strategies it compares on joint moments
(:mod:`grfdist.experiment.joint_moments`)."""

from __future__ import annotations

import string
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, PositiveFloat, field_validator

__all__ = ["InverseDynamicsConfig"]

FIELDS = {"subject", "stem"}


class InverseDynamicsConfig(BaseModel):
    """OpenSim's inverse dynamics of each recorded trial with the measured loads and with
    each strategy's whole-trial loads (the ``opensim`` extra: ``pip install -e
    '.[opensim]'``); writes ``joint_moments.csv`` and ``joint_moments_summary.csv`` /
    ``.md``. Patterns are relative to ``data.dir``, or where the trial's marker file sits in
    a folder named after its subject at any depth under it, to that folder's parent; they
    may hold ``{subject}`` (the trial's subject, its folder's name) and ``{stem}`` (the
    marker file's path from that base without suffix, so with its subject folder when the
    trials sit in subject folders)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)  # every number finite

    model: str = Field(description="the subject's scaled OpenSim model (.osim), a pattern of "
                       "{subject} and {stem} relative to data.dir")
    coordinates: str = Field(description="the trial's inverse kinematics (.mot), a pattern of "
                             "{subject} and {stem} relative to data.dir; its time range is the "
                             "range of the inverse dynamics")
    lowpass_hz: PositiveFloat = Field(6.0, description="Hz, OpenSim's low-pass of the coordinates")
    frame: tuple[str, str, str] | Literal["auto"] = Field(
        "auto", description="the model ground's axes that become grfdist's x, y, z (as "
        "data.settings.frame), the frame the loads are written in; auto: the one that puts the "
        "coordinates' pelvis_tx/ty/tz on the pelvis markers (grfdist.experiment.ik_frame)")
    demands: list[Literal["plates", "markers"]] | None = Field(
        None, description="demand sources compared in this run; None: data.demand only. The "
        "other source is loaded and solved for the joint moments alone (the run's other tables "
        "keep data.demand)")

    @field_validator("model", "coordinates")
    @classmethod
    def _pattern(cls, value: str) -> str:
        try:
            names = {f for _, f, _, _ in string.Formatter().parse(value) if f is not None}
        except ValueError as exc:
            raise ValueError(f"{value!r}: {exc}") from None
        unknown = names - FIELDS
        if unknown:
            raise ValueError(f"{value!r}: only {{subject}} and {{stem}} can be filled in, not "
                             f"{sorted(unknown)}")
        return value

    @field_validator("frame")
    @classmethod
    def _a_rotation(cls, value):
        if value != "auto":
            from ..human.recordings.lab_frames import frame_matrix
            frame_matrix(value)  # a FrameError (a ValueError) names the spec
        return value

    @field_validator("demands")
    @classmethod
    def _distinct(cls, value):
        if value is not None and (not value or len(set(value)) != len(value)):
            raise ValueError(f"demands {value} must be distinct and not empty")
        return value
