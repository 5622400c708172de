# Laboratory preset: the OpenSim conversion of Schreiber & Moissenet (2019),
# "A multimodal dataset of human gait at different walking speeds established on
# injury-free adult participants", Scientific Data 6:111, doi:10.1038/s41597-019-0124-4.
# Keys are those of data.settings (grfdist.human.recordings.settings.LabSettings); a
# configuration's data.settings override them key by key (body_markers role by role).

# foot name -> landmark role -> marker (.trc names; no toe-tip marker in this dataset)
feet:
  L: {heel: L_FCC, first_met: L_FM1, second_met: L_FM2, fifth_met: L_FM5,
      lateral_malleolus: L_FAL, medial_malleolus: L_TAM}
  R: {heel: R_FCC, first_met: R_FM1, second_met: R_FM2, fifth_met: R_FM5,
      lateral_malleolus: R_FAL, medial_malleolus: R_TAM}
# plate columns and feet: null reads them from each trial's OpenSim _grf.xml ...
plates: null
# ... whose applied_to_body names map to the feet
body_to_foot: {calcn_l: L, calcn_r: R}
# lab axes that become grfdist's x, y, z: OpenSim's Y-up frame (X forward, Z right)
frame: [x, -z, y]
# the C3D files' lab frame: Z up; X backward, Y right in the trials walking along the lab's -X
# (7 of the 12), whose OpenSim files are that frame turned 180 degrees about the vertical; the
# OpenSim conversion turned each trial to walk along +X, so the other 5 are not turned
# (grfdist finds the walking direction itself; the inverse dynamics find each trial's frame)
c3d_frame: [-x, -y, z]
# null: the .trc file's own Units (millimetres here)
marker_units: null
# walkway surface height [m] in the z-up frame
ground_height: 0.0
# overground walking
treadmill: null
# markers whose mean is the pelvis centre (gait events, walking direction)
pelvis_markers: [L_IAS, R_IAS, L_IPS, R_IPS]
# landmarks of the body-segment model (data.demand: markers)
body_markers:
  trunk: {c7: CV7, jugular_notch: SJN}
  left: {asis: L_IAS, psis: L_IPS, acromion: L_SAE, elbow_lateral: L_HLE, elbow_medial: L_HME,
         wrist_radial: L_RSP, wrist_ulnar: L_UHE, mc2: L_HM2, mc5: L_HM5, knee_lateral: L_FLE,
         knee_medial: L_FME, ankle_lateral: L_FAL, ankle_medial: L_TAM, heel: L_FCC,
         mt1: L_FM1, mt5: L_FM5}
  right: {asis: R_IAS, psis: R_IPS, acromion: R_SAE, elbow_lateral: R_HLE, elbow_medial: R_HME,
          wrist_radial: R_RSP, wrist_ulnar: R_UHE, mc2: R_HM2, mc5: R_HM5, knee_lateral: R_FLE,
          knee_medial: R_FME, ankle_lateral: R_FAL, ankle_medial: R_TAM, heel: R_FCC,
          mt1: R_FM1, mt5: R_FM5}
