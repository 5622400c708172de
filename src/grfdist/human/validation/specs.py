"""What a validation scores (:class:`TrialSpec`), the body masses, the exclusions and the
citation of the shared dataset: defined in :mod:`grfdist.human.recordings.specs` (read
without the validation pipeline, so ``grfdist check`` stays quick), named here too."""

from ..recordings.specs import (CITATION, Exclusion, TrialSpec, ValidationError, body_mass,
                                check_distinct, check_named_subjects, default_data_dir, find_trials,
                                is_c3d, read_masses, scan_trials, trial_specs)

__all__ = ["CITATION", "Exclusion", "TrialSpec", "ValidationError", "body_mass", "check_distinct",
           "check_named_subjects", "default_data_dir", "find_trials", "is_c3d", "read_masses",
           "scan_trials", "trial_specs"]
