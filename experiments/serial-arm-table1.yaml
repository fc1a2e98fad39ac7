# The Table 1 path of Li et al. 2015 with a serial industrial arm holding the distal fragment
# (models/kuka-kr16-2.yaml) instead of the Stewart platform: inverse dynamics, the joint torques
# (N m) the arm must apply, tau = J^T W, with W the wrench the legs of paper-table1.yaml supply.
# Same muscles, path, profile and checkpoints as paper-table1.yaml, so every muscle force is the
# same as there (the robot does not enter the muscle forces): the one declared check below says
# so, and holds with the value of the hexapod run. Serial arms in fracture reduction: REPOROBO,
# Westphal et al. (../shared/reference/literature.md). Forward dynamics with an arm is refused
# at load (exit 2): the forward DAE drives Stewart legs.
name: serial-arm-table1
description: >-
  Table 1 path (cumulative, 0.5 s ramps) held by a KUKA KR 16-2 six-axis arm through a 250 mm fixing
  support; Rajagopal 2016 muscles as identified for paper-table1.yaml; inverse dynamics to joint torques.
robot: ../models/kuka-kr16-2.yaml
model: ../models/femur-lower-middle-rajagopal-identified.yaml
analysis: inverse
gravity_m_s2: [0, 0, -9.81]   # supine patient: Z (anterior) is up
start_pose: {translation_mm: [0, 0, 0], rotation_deg: [0, 0, 0]}
pivot_in_platform_mm: [0, 0, 0]
sample_rate_hz: 100
sequence: cumulative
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
  # Fitted in paper-table1.yaml (this is its calibrated model); here it checks that the arm
  # leaves the muscle side of the problem unchanged.
  - peak-muscle-force: {name: "peak muscle force at 20 mm (paper: about 230 N, biceps femoris short head)", at: stretch-20mm, target_n: 230, rel_tol: 0.10, muscle: bfsh_r}
