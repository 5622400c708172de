"""Recorded human walking, in three parts by concern: :mod:`.recordings` (reading and
writing a laboratory's files, its settings, ``grfdist inspect``), :mod:`.body` (feet,
gait events, walking direction, the body-segment demand, the markers' clock) and
:mod:`.validation` (a trial as a Problem with its measured per-foot wrenches, the scores,
the pipeline over a folder). The studies over them live in :mod:`grfdist.studies`.

Data of the default settings: Schreiber & Moissenet (2019), Scientific Data 6:111,
doi:10.1038/s41597-019-0124-4 (OpenSim conversion, one force plate per foot).
"""

from ..lazy_names import lazy_attributes

# loaded on first use, so that ``grfdist inspect`` (the readers) does not import the
# validation pipeline with pandas and scipy
_LAZY = {
    "GaitEvent": "body.events", "detect_events": "body.events", "support_from_events": "body.events",
    "FootGeometry": "body.feet", "foot_geometry": "body.feet",
    "frame_matrix": "recordings.lab_frames", "to_z_up": "recordings.lab_frames",
    "read_external_loads": "recordings.readers", "read_mot": "recordings.readers",
    "read_trc": "recordings.readers",
    "FootMarkers": "recordings.settings", "LabSettings": "recordings.settings",
    "PlateColumns": "recordings.settings",
    **dict.fromkeys(["CITATION", "Exclusion", "TrialSpec", "ValidationError", "ValidationResult",
                     "default_data_dir", "evaluate", "prepare", "validate"], "validation"),
    "pearson_r": "validation.scoring", "rmse": "validation.scoring", "score_split": "validation.scoring",
    **dict.fromkeys(["MeasuredFeet", "Trial", "build_trial", "load_trial"], "validation.trial"),
}

__all__ = [
    "CITATION", "Exclusion", "FootGeometry", "FootMarkers", "GaitEvent", "LabSettings", "MeasuredFeet",
    "PlateColumns", "Trial", "ValidationResult", "build_trial", "default_data_dir",
    "detect_events", "evaluate", "foot_geometry", "frame_matrix", "load_trial", "pearson_r",
    "prepare", "read_external_loads", "read_mot", "read_trc", "rmse", "score_split",
    "support_from_events", "to_z_up", "TrialSpec", "validate", "ValidationError",
]


__getattr__, __dir__ = lazy_attributes(__name__, _LAZY, __all__)
