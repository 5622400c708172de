"""Validation of strategies against recorded walking: a trial as a Problem with its
measured per-foot wrenches (:mod:`.trial`), the scores of a split against them
(:mod:`.scoring`) and the pipeline over a folder of trials (:mod:`.pipeline`)."""

from .pipeline import (CITATION, SUMMARY_COLUMNS, TOTAL_SUMMARY_COLUMNS, Exclusion, PreparedTrial,
                       TrialSpec, ValidationError, ValidationResult, default_data_dir, evaluate,
                       event_errors, find_trials, prepare, read_masses, summarise, validate)

__all__ = ["CITATION", "SUMMARY_COLUMNS", "TOTAL_SUMMARY_COLUMNS", "Exclusion", "PreparedTrial",
           "TrialSpec", "ValidationError", "ValidationResult", "default_data_dir", "evaluate",
           "event_errors", "find_trials", "prepare", "read_masses", "summarise", "validate"]
