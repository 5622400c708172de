# Strategies compared on joint moments: OpenSim's inverse dynamics of each trial with the
# plates' measured loads and with each strategy's whole-trial loads, for both demand sources.
# Data: Schreiber C. & Moissenet F. (2019), Scientific Data 6:111, doi:10.1038/s41597-019-0124-4.
#   pip install -e '.[opensim]'
#   grfdist run configs/human_joint_moments.yaml --set data.dir=../shared/gait/schreiber2019
# The run's own tables (validation, summary, samples) use data.demand (plates); the joint
# moments are compared for both sources: inverse_dynamics.demands loads and solves the
# markers' demand too, with the markers' chain of configs/human_markers.yaml (marker_lead:
# subject, 15 Hz low-pass; those settings do not touch the plates' demand).
# Patterns relative to the folder holding the subject folders (data.dir, or deeper):
# {subject} the subject's folder, {stem} the marker file from there without its suffix
# (so 2014001/2014001_C4_05).
name: human_joint_moments
description: >
  Twelve trials of six subjects (preferred and fast speed); ankle, knee and hip sagittal
  moments from OpenSim's inverse dynamics with each strategy's loads against those with the
  measured loads, RMSE in N m/kg over the measured double support and each leg's stance,
  demand from the plates and from the markers.
data:
  dir: null          # null: $GRFDIST_GAIT_DATA or ../shared/gait
  demand: plates
  settings:
    marker_lead: subject
    marker_cutoff: 15.0
  inverse_dynamics:
    model: "{subject}/{subject}_scaledModelAdjusted.osim"
    coordinates: "{stem}_ik.mot"
    lowpass_hz: 6.0
    demands: [plates, markers]
  citation: >-
    Schreiber C. & Moissenet F. (2019). A multimodal dataset of human gait at different
    walking speeds established on injury-free adult participants. Scientific Data 6:111,
    doi:10.1038/s41597-019-0124-4.
output:
  opensim: true
strategies:
  - name: rocker_lever
  # the CoP priors fitted to the CoP instead of the vertical force (grfdist.studies.fitting.
  # fit_rocker(prepared, priors_to="cop") on the 12 trials, plates' support mask): the
  # better joint moments for a vertical RMSE 1.83 % BW instead of 1.80
  - name: rocker_lever
    label: rocker_lever_moments
    params: {trailing_cop: 0.697, leading_cop_start: 0.079, leading_cop_gain: 0.184,
             pivot_height: 2.16, shear_exchange: 0.22, exchange_ap_weight: -2.09}
  - name: rocker_anchored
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
