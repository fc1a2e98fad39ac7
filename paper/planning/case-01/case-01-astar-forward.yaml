# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-01-astar-forward"
description: "astar path planned by `reductio plan` for case case-01"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [10, -10, 0.0000000000000012246467991473533], rotation_deg: [10, 0.00000000000000024848083448933725, 5.000000000000001]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - rotate: {label: "A*: rotate towards the goal orientation", axis: [-9.993646549578727, -0.43633203144900573, -4.9872979408322395], amount_deg: 11.177499619781015, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-2.8000000000000003, 0, 0], amount_mm: 2.8000000000000003, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.333333333333334, 0], amount_mm: 3.333333333333334, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.599999999999999, 0, 0], amount_mm: 5.599999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.333333333333333, 0], amount_mm: 3.333333333333333, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.6000000000000005, 0, 0], amount_mm: 5.6000000000000005, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.333333333333333, -0.0000000000000012246467991473533], amount_mm: 3.333333333333333, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
