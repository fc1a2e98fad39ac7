# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-08-optimize"
description: "optimize path planned by `reductio plan` for case case-08"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [18.000000000000004, -14, 0.0000000000000017145055188062946], rotation_deg: [12, 19.999999999999993, 0.00000000000000042308444951971]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-14.449994479794318, 8.200712384132252, -0.9248642269906142], rotation_deg: [-1.1604988076759095, -1.6459337604537219, -0.046389060535008304], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-5.261751847109255, 2.906930328658078, 0.8528040982445574], rotation_deg: [-8.061740474448404, -12.914315189475364, 1.6463639743233727], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5000000000000001}}}
  - move: {label: "optimised move 3", translation_mm: [-0.06627918552117246, 0.0378057389364716, -0.02610530385026096], rotation_deg: [-0.0002683714874096884, -0.0008019823110782347, -0.00004127770801523672], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-2.2219744875752565, 2.854551548273198, 0.09816543259631598], rotation_deg: [-2.6841876599659704, -5.336409718639657, 0.5951553536653431], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
