# Li et al. 2015, Table 1: the reduction path of a lower-middle femoral shaft fracture.
name: paper-table1-gait2392-arm
description: >-
  Delp 1990 / gait2392 muscles (models/femur-lower-middle-8b.yaml, straight lines), unchanged, on the
  support-arm robot at its nominal 250 mm offset, inverse dynamics. Nothing is fitted: every number is a
  prediction. Rotations pivot about the distal fragment's fracture end (A's origin). Speeds as in the paper,
  with 0.5 s acceleration ramps instead of velocity steps.
robot: ../models/hexapod-support-arm.yaml
model: ../models/femur-lower-middle-8b.yaml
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
