"""The ``data`` section of an experiment (recorded trials scored against their force
plates): the folder, the trials (paths or :class:`TrialFiles` mappings), the body masses
(``mass``, ``masses``, an :class:`Anthropometrics` table), the windows, the demand
source, the typed laboratory settings (:class:`~grfdist.human.recordings.settings.LabSettings`)
and the OpenSim inverse dynamics; and :class:`Strict`, the base of every config model."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, NonNegativeFloat, PositiveFloat, field_validator, \
    model_validator

from ..human.recordings.settings import LabSettings
from .config_checks import check_trial_list
from .inverse_dynamics_config import InverseDynamicsConfig

__all__ = ["Anthropometrics", "RecordedData", "Strict", "TrialFiles"]


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)  # every number finite


class TrialFiles(Strict):
    """One trial of ``data.trials`` given as a mapping (paths relative to ``data.dir``
    or absolute)."""

    markers: Path
    forces: Path | None = Field(None, description="default: data.forces applied to the marker file")
    subject: str | None = Field(None, description="default: the marker file's folder name")
    condition: str | None = Field(None, description="default: from the name (_C4_)")
    mass: float | None = Field(None, gt=0, allow_inf_nan=False,
                               description="kg; default: data.masses / data.mass / anthropometrics")

    @field_validator("subject", mode="before")
    @classmethod
    def _subject_as_text(cls, value):
        return str(value) if isinstance(value, int) and not isinstance(value, bool) else value


class Anthropometrics(Strict):
    """A table of body masses (CSV, comma or semicolon separated)."""

    file: Path = Field(description="relative to data.dir or absolute")
    subject_column: str = "subjectID"
    mass_column: str = Field("mass", description="kg")
    sex_column: str | None = Field(None, description="male/female (M, H, W, F) for the segment "
                                   "tables of data.demand: markers; None: a gender or sex column")


class RecordedData(Strict):
    """Recorded human trials scored against their force plates (instead of ``motion``):
    a folder in the layout of Schreiber & Moissenet (2019) or one described by
    ``settings`` (marker names, plate columns, frame, treadmill: see
    :class:`grfdist.human.recordings.settings.LabSettings`).

    Trials: ``trials`` lists marker files or ``{markers, forces, subject, mass,
    condition}`` mappings; None scans ``dir`` for ``.trc`` files whose force file
    (``forces``, a pattern of ``{stem}`` and ``{subject}``) exists, listing the others
    as exclusions. Body mass [kg], first found: the trial's ``mass``,
    ``masses[subject]``, ``mass``, the ``anthropometrics`` table (default: any
    ``anthropometrics.csv`` under ``dir`` with columns subjectID, mass)."""

    dir: Path | None = Field(None, description="trial folder; None: $GRFDIST_GAIT_DATA or ../shared/gait")
    oracle: bool = Field(False, description="support mask from the plates (labelled as such)")
    margin: NonNegativeFloat = Field(0.0, description="s, each kinematic stance widened at both ends")
    threshold: PositiveFloat = Field(20.0, description="N, a plate carries its foot above this")
    trials: list[str | TrialFiles] | None = Field(
        None, description="marker files or {markers, forces, subject, mass, condition}; None: all under dir")
    forces: str = Field("{stem}_grf.mot", description="force file of a marker file: {stem}, {subject}")
    subject_pattern: str | None = Field(
        None, description="regular expression finding a trial's subject in its marker file's name "
        "(group 'subject', else the first group), e.g. '^(P\\d+)_'; None: the folder's name")
    windows: Literal["all", "best"] = Field(
        "all", description="all: every complete double support; best: the one of highest load")
    mass: float | None = Field(None, gt=0, allow_inf_nan=False,
                               description="kg, of every trial without another mass")
    masses: dict[str, Annotated[float, Field(gt=0, allow_inf_nan=False)]] = Field(
        default_factory=dict, description="subject -> kg")
    anthropometrics: Anthropometrics | None = None
    citation: str | None = Field(None, description="the data's citation, written into the outputs")
    settings: LabSettings = Field(
        default_factory=LabSettings, description="the laboratory's names and checks over a "
        "preset (preset: schreiber2019, the default), validated once (LabSettings)")
    demand: Literal["plates", "markers"] = Field(
        "plates", description="total wrench from the plates, or from the markers' body-segment "
        "model (grfdist.human.body.segments; the plates then give only the scores)")
    inverse_dynamics: InverseDynamicsConfig | None = Field(
        None, description="OpenSim's inverse dynamics per trial with the measured and the "
        "predicted loads, strategies compared on joint moments (the opensim extra)")

    @field_validator("masses", mode="before")
    @classmethod
    def _subjects_as_text(cls, value):
        return {str(k): v for k, v in value.items()} if isinstance(value, dict) else value

    @field_validator("trials")
    @classmethod
    def _distinct_trials(cls, value):
        return check_trial_list(value)

    @model_validator(mode="after")
    def _forces_pattern(self):
        if "{stem}" not in self.forces and "{subject}" not in self.forces:
            raise ValueError(f"forces {self.forces!r} must contain {{stem}} (the marker file's "
                             "name without suffix), e.g. '{stem}_grf.mot'")
        return self

    def lab_settings(self) -> LabSettings:
        """The validated settings (the same object on every call)."""
        return self.settings

    def folder(self) -> Path:
        from ..human.recordings.specs import default_data_dir
        folder = self.dir if self.dir is not None else default_data_dir()
        if folder is None:
            import os
            env = os.environ.get("GRFDIST_GAIT_DATA")
            if env:  # set, but not to a folder
                raise ValueError(f"no gait data folder: $GRFDIST_GAIT_DATA is {env!r}, not a folder; "
                                 "set data.dir or correct it")
            raise ValueError("no gait data folder: set data.dir or GRFDIST_GAIT_DATA")
        return Path(folder)

    def trial_specs(self, folder: Path):
        """The ``trials`` as :class:`grfdist.human.recordings.specs.TrialSpec` (None: scan)."""
        from ..human.recordings.specs import TrialSpec
        if self.trials is None:
            return None
        def place(path):
            return None if path is None else (path if path.is_absolute() else folder / path)
        specs = []
        for item in self.trials:
            if isinstance(item, str):
                specs.append(TrialSpec(place(Path(item))))
            else:
                specs.append(TrialSpec(place(item.markers), place(item.forces), item.subject,
                                       item.mass, item.condition))
        return specs

    def subject_masses(self, folder: Path) -> dict[str, float]:
        """subject -> kg: the anthropometrics table, overridden by ``mass`` (every
        subject's, when given) and by ``masses`` (the order of the class docstring)."""
        from ..human.recordings.specs import read_masses
        if self.anthropometrics is None:
            table = read_masses(folder)
        else:
            a = self.anthropometrics
            table = read_masses(folder, a.file, a.subject_column, a.mass_column)
        if self.mass is not None:
            table = dict.fromkeys(table, float(self.mass))
        return {**table, **self.masses}

    def subject_sexes(self, folder: Path) -> dict[str, str | None]:
        """subject -> 'male' / 'female' / None for the body-segment tables
        (:func:`grfdist.human.recordings.anthropometrics.read_sexes`)."""
        from ..human.recordings.anthropometrics import read_sexes
        if self.anthropometrics is None:
            return read_sexes(folder)
        a = self.anthropometrics
        return read_sexes(folder, a.file, a.subject_column, a.sex_column)


