# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-08-baseline-forward"
description: "baseline path planned by `reductio plan` for case case-08"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [18.000000000000004, -14, 0.0000000000000017145055188062946], rotation_deg: [12, 19.999999999999993, 0.00000000000000042308444951971]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - translate: {label: "stretch along the axis (-X)", axis: [-22.000000000000004, 0, 0], amount_mm: 22.000000000000004, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "translate normal to the axis", axis: [0, 14, -0.0000000000000017145055188062946], amount_mm: 14, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - rotate: {label: "rotate to the goal orientation", axis: [-11.877727474309026, -19.926540713881593, 2.0943638232228916], amount_deg: 23.292354853040536, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
