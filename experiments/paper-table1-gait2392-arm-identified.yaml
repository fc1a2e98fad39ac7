# Li et al. 2015, Table 1: the reduction path of a lower-middle femoral shaft fracture.
name: paper-table1-gait2392-arm-identified
description: >-
  Identified variant on the Delp 1990 / gait2392 muscles (models/femur-lower-middle-8b.yaml, straight lines),
  the robot as the paper built it; the same two declared parameters as experiments/paper-table1.yaml (the
  support offset and one global rest-length factor) fitted to the two 20 mm values only (600 N rod, 230 N short
  head); every other number is a prediction. Rotations pivot about the distal fragment's fracture end (A's
  origin). Speeds as in the paper, with 0.5 s acceleration ramps instead of velocity steps.
robot: ../models/hexapod-support-arm-gait2392-identified.yaml   # written by `reductio calibrate` (below)
model: ../models/femur-lower-middle-8b-identified.yaml         # written by `reductio calibrate` (below)
analysis: inverse
gravity_m_s2: [0, 0, -9.81]   # supine patient: Z (anterior) is up
start_pose: {translation_mm: [0, 0, 0], rotation_deg: [0, 0, 0]}
pivot_in_platform_mm: [0, 0, 0]
sample_rate_hz: 100
sequence: cumulative   # Table 1 read as one path; experiments/paper-table1-independent.yaml reads it the other way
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
# `reductio calibrate experiments/paper-table1-gait2392-arm-identified.yaml` fits the support offset and
# a global rest-length factor (L0 and L_ts of every muscle) to the two 20 mm values. FITTED: those two.
# PREDICTED: both 10 mm values, which muscle carries each peak, the growth order, the dominant muscle.
calibration:
  base_model: ../models/femur-lower-middle-8b.yaml
  writes: ../models/femur-lower-middle-8b-identified.yaml
  base_robot: ../models/hexapod-support-arm.yaml
  writes_robot: ../models/hexapod-support-arm-gait2392-identified.yaml
  parameters:
    - {name: support, kind: support-offset-factor, initial: 1.0, min: 0.4, max: 2.0}
    - {name: contracture, kind: rest-length-factor, initial: 1.0, min: 0.8, max: 1.3}
  targets:
    - "peak rod force at 20 mm of stretch (paper: about 600 N)"
    - "peak muscle force at 20 mm (paper: about 230 N, biceps femoris short head)"
  tolerance: 0.005
  max_iterations: 400
