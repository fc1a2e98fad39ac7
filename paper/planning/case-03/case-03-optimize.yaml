# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-03-optimize"
description: "optimize path planned by `reductio plan` for case case-03"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [20, -18.000000000000004, 0.000000000000002204364238465236], rotation_deg: [-19.999999999999996, 0.0000000000000001987846675914698, 5]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-10.572775065009033, 6.814913485099466, 0.48953011569502414], rotation_deg: [4.81807193150065, -0.6277709939077585, -2.0742388946365553], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-9.24045016940019, 6.5507748125078935, -0.1586176656723523], rotation_deg: [2.5243642060839697, -0.5410558792155491, -1.0232430632899396], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [-0.000007932469021920685, 0.000012140485097268672, -0.000007551111699138392], rotation_deg: [0.0008380895207054206, -0.00011638889505744472, -0.00035444755664934465], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-4.186766833121755, 4.634299561907546, -0.33090489891097485], rotation_deg: [12.707992241216369, 1.7960049153920807, -1.6193929782499998], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
