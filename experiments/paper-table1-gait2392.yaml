# Li et al. 2015, Table 1, first reproduction attempt (kept for comparison): Delp 1990 / gait2392 muscles
# and the coaxial ring hexapod. The current reproduction is experiments/paper-table1.yaml.
name: paper-table1-gait2392
description: >-
  Table 1 of Li et al. 2015 on the paper's likely 8 gait2392 muscles (calibrated) and the default hexapod, inverse
  dynamics. Rotations pivot about the distal fragment's fracture end (A's origin). Speeds as in
  the paper, with 0.5 s acceleration ramps instead of the paper's velocity steps.
robot: ../models/hexapod-default.yaml
model: ../models/femur-lower-middle-8b-calibrated.yaml   # written by `reductio calibrate` (below)
analysis: inverse
gravity_m_s2: [0, 0, -9.81]   # supine patient: Z (anterior) is up
start_pose: {translation_mm: [0, 0, 0], rotation_deg: [0, 0, 0]}
pivot_in_platform_mm: [0, 0, 0]
sample_rate_hz: 100
profile: {trapezoidal: {accel_time_s: 0.5}}
actions:
  - translate: {label: "stretch along the axis (-X)", axis: [-1, 0, 0], amount_mm: 20, speed_mm_s: 5}
  - translate: {label: "translate normal to the axis (+Y)", axis: [0, 1, 0], amount_mm: 40, speed_mm_s: 5}
  - rotate: {label: "rotate normal to the axis (+Z)", axis: [0, 0, 1], amount_deg: 30, speed_deg_s: 8}
  - rotate: {label: "rotate about the axis (+X)", axis: [1, 0, 0], amount_deg: 30, speed_deg_s: 8}
checkpoints:
  - {name: stretch-10mm, action: 1, progress: 10}
  - {name: stretch-20mm, action: 1, progress: 20}
checks:
  - peak-leg-force: {name: "peak rod force at 10 mm of stretch (paper: about 200 N)", at: stretch-10mm, target_n: 200, rel_tol: 0.15}
  - peak-leg-force: {name: "peak rod force at 20 mm of stretch (paper: about 600 N)", at: stretch-20mm, target_n: 600, rel_tol: 0.10}
  - peak-muscle-force: {name: "peak muscle force at 10 mm (paper: about 80 N, biceps femoris short head)", at: stretch-10mm, target_n: 80, rel_tol: 0.15, muscle: bifemsh_r}
  - peak-muscle-force: {name: "peak muscle force at 20 mm (paper: about 230 N, biceps femoris short head)", at: stretch-20mm, target_n: 230, rel_tol: 0.10, muscle: bifemsh_r}
  - growth-order: {name: "force growth: stretch fastest, rotation normal to the axis next, translation and axial rotation slowest", order: [[1], [3], [2, 4]]}
  - dominant-muscle: {name: "biceps femoris long head largest during the translation and rotation actions", actions: [2, 3, 4], muscle: bifemlh_r}
# `reductio calibrate experiments/paper-table1.yaml` fits the contracture factor of the base model
# to the paper's 20 mm peak muscle force and writes the calibrated model `model:` points at.
# The 20 mm rod force (600 N) is NOT a target: the ratio rod force / muscle force is set by the
# robot geometry (which the paper does not give) and by which muscles are taut, and
# paper/muscle-set-study.md shows that no pair of global muscle factors reaches both 20 mm values
# with this hexapod (best residuals -0.62 / +0.17); fitting F0 to the rod force would only distort
# the muscle forces. The rod checks stay above as predictions and fail honestly.
calibration:
  base_model: ../models/femur-lower-middle-8b.yaml
  writes: ../models/femur-lower-middle-8b-calibrated.yaml
  parameters:
    - {name: contracture, kind: rest-length-factor, initial: 1.0, min: 0.7, max: 1.1}
  targets:
    - "peak muscle force at 20 mm (paper: about 230 N, biceps femoris short head)"
  tolerance: 0.005
  max_iterations: 400
