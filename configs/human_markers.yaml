# The whole chain from kinematics: the demand (total wrench) from the markers' body-segment
# model, split by every strategy, scored against the force plates.
# Data: Schreiber C. & Moissenet F. (2019), Scientific Data 6:111, doi:10.1038/s41597-019-0124-4.
#   grfdist run configs/human_markers.yaml --set data.dir=../shared/gait/schreiber2019
# Settings: each trial's marker clock calibrated on its subject's other trial (marker_lead:
# subject, the mean lead that aligns their CoM acceleration with their plates' total vertical
# force; the scored trial's own plates only score it; `auto` aligns each trial on its own) and
# a 15 Hz low-pass, the cut-off chosen on five subjects' total vertical RMSE and scored on the
# sixth for every subject (experiments/marker_demand.py --loso-cutoffs).
# rocker_lever_phase: rocker_lever with its phase prior (the ZMP share blended with a ramp of
# the time within double support); phase_weight 0.3, phase_start 0.35, phase_end 0.9 is the
# fit to these twelve trials, so its score here is in-sample. The held-out score, the prior
# fitted with one subject left out at a time, comes from
#   python experiments/marker_demand.py --cutoff 15 --fit-clock subject --phase-loso
name: human_markers
description: >
  Twelve trials of six subjects (preferred and fast speed), demand from markers alone;
  per-foot vertical, antero-posterior and medio-lateral force RMSE in % body weight over
  the measured double support, and the total force and ZMP against the plates.
data:
  dir: null          # null: $GRFDIST_GAIT_DATA or ../shared/gait
  demand: markers
  settings:
    marker_lead: subject
    marker_cutoff: 15.0
  citation: >-
    Schreiber C. & Moissenet F. (2019). A multimodal dataset of human gait at different
    walking speeds established on injury-free adult participants. Scientific Data 6:111,
    doi:10.1038/s41597-019-0124-4.
strategies:
  - name: rocker_lever
  - name: rocker_lever
    label: rocker_lever_phase
    params: {phase_weight: 0.3, phase_start: 0.35, phase_end: 0.9}
  - name: kajita_ratio
  - name: pseudo_inverse
  - name: min_norm
  - name: min_friction
  - name: cop_in_foot
  - name: smooth_transition
  - name: zielinska_trojnacki
