# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-10-astar-forward"
description: "astar path planned by `reductio plan` for case case-10"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [28, -18.000000000000004, 0.000000000000002204364238465236], rotation_deg: [22.000000000000004, 12, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - rotate: {label: "A*: rotate towards the goal orientation", axis: [-21.919125677054964, -11.851987231622712, 2.3037929419791148], amount_deg: 25.024490678225416, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.818181818181819, 0, 0], amount_mm: 5.818181818181819, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-8.727272727272728, 0, 0], amount_mm: 8.727272727272728, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.999999999999999, 0], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.8181818181818175, 0, 0], amount_mm: 5.8181818181818175, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.818181818181819, 0, 0], amount_mm: 5.818181818181819, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.818181818181816, 0, 0], amount_mm: 5.818181818181816, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.999999999999999, -0.000000000000002204364238465236], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
