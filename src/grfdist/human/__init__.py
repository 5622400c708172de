"""Recorded human walking, in three parts by concern: :mod:`.recordings` (reading and
writing a laboratory's files, its settings, ``grfdist inspect``), :mod:`.body` (feet,
gait events, walking direction, the body-segment demand, the markers' clock) and
:mod:`.validation` (a trial as a Problem with its measured per-foot wrenches, the scores,
the pipeline over a folder). The studies over them live in :mod:`grfdist.studies`.

Data of the default settings: Schreiber & Moissenet (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4 (OpenSim conversion, one force plate per foot).
"""

from .body.events import GaitEvent, detect_events, support_from_events
from .body.feet import FootGeometry, foot_geometry
from .recordings.lab_frames import frame_matrix, to_z_up
from .recordings.readers import read_external_loads, read_mot, read_trc
from .recordings.settings import FootMarkers, LabSettings, PlateColumns
from .validation import (CITATION, Exclusion, TrialSpec, ValidationError, ValidationResult,
                         default_data_dir, evaluate, prepare, validate)
from .validation.scoring import pearson_r, rmse, score_split
from .validation.trial import MeasuredFeet, Trial, build_trial, load_trial

__all__ = [
    "CITATION", "Exclusion", "FootGeometry", "FootMarkers", "GaitEvent", "LabSettings", "MeasuredFeet",
    "PlateColumns", "Trial", "ValidationResult", "build_trial", "default_data_dir",
    "detect_events", "evaluate", "foot_geometry", "frame_matrix", "load_trial", "pearson_r",
    "prepare", "read_external_loads", "read_mot", "read_trc", "rmse", "score_split",
    "support_from_events", "to_z_up", "TrialSpec", "validate", "ValidationError",
]
