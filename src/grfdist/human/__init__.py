"""Recorded human walking: readers and writers, markers -> feet, gait events, treadmill
and walking direction, trial -> Problem, scores against the measured per-foot wrenches,
the validation over a folder, and ``inspect`` (what a folder holds, a config for it).

Data of the default settings: Schreiber & Moissenet (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4 (OpenSim conversion, one force plate per foot).
"""

from .events import GaitEvent, detect_events, support_from_events
from .feet import FootGeometry, foot_geometry
from .frames import frame_matrix, to_z_up
from .readers import read_external_loads, read_mot, read_trc
from .scoring import pearson_r, rmse, score_split
from .settings import FootMarkers, LabSettings, PlateColumns
from .trial import MeasuredFeet, Trial, build_trial, load_trial
from .validation import (CITATION, Exclusion, TrialSpec, ValidationError, ValidationResult,
                         default_data_dir, evaluate, prepare, validate)

__all__ = [
    "CITATION", "Exclusion", "FootGeometry", "FootMarkers", "GaitEvent", "LabSettings", "MeasuredFeet",
    "PlateColumns", "Trial", "ValidationResult", "build_trial", "default_data_dir",
    "detect_events", "evaluate", "foot_geometry", "frame_matrix", "load_trial", "pearson_r",
    "prepare", "read_external_loads", "read_mot", "read_trc", "rmse", "score_split",
    "support_from_events", "to_z_up", "TrialSpec", "validate", "ValidationError",
]
