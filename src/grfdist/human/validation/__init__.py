"""Validation of strategies against recorded walking: what is scored (:mod:`.specs`),
a trial as a Problem with its measured per-foot wrenches (:mod:`.trial`), its scored
windows as cases (:mod:`.cases`), the scores of a split (:mod:`.scoring`, :mod:`.rows`)
and the pipeline over a folder of trials (:mod:`.pipeline`)."""

from .cases import Prepared, PreparedTrial, load_cases, prepare
from .pipeline import ValidationResult, case_keys, evaluate, event_errors, validate
from .rows import SUMMARY_COLUMNS, TOTAL_SUMMARY_COLUMNS, summarise
from .specs import (CITATION, Exclusion, TrialSpec, ValidationError, default_data_dir, find_trials,
                    read_masses, scan_trials)

__all__ = ["CITATION", "SUMMARY_COLUMNS", "TOTAL_SUMMARY_COLUMNS", "Exclusion", "Prepared",
           "PreparedTrial", "TrialSpec", "ValidationError", "ValidationResult", "case_keys",
           "default_data_dir", "evaluate", "event_errors", "find_trials", "load_cases", "prepare",
           "read_masses", "scan_trials", "summarise", "validate"]
