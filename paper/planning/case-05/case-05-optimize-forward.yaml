# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-05-optimize-forward"
description: "optimize path planned by `reductio plan` for case case-05"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [30, -18.000000000000004, 0.000000000000002204364238465236], rotation_deg: [25, 0.0000000000000003975693351829396, 10]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-25.42594170951882, 3.17915248652683, 0.12391927636320298], rotation_deg: [-10.745100538379019, -3.73063865144504, -0.2781437518861541], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-8.472182558073918, 2.3020464036052104, -2.7464787499376744], rotation_deg: [-1.4550788502773704, 2.0405599799747596, -1.9848937929114587], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [2.39068923407728, 6.365633994379232, 3.1304609989027927], rotation_deg: [0.0002653163496946286, -0.0008031273638541773, -0.0008279435285470804], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-2.492564966484541, 6.153167115488729, -0.507901525328323], rotation_deg: [-12.60074377048403, -1.2896059240570106, -7.849664539025242], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
