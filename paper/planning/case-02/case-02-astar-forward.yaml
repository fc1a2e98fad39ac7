# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-02-astar-forward"
description: "astar path planned by `reductio plan` for case case-02"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [15, -12, 0.000000000000001469576158976824], rotation_deg: [14.999999999999998, 10, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - rotate: {label: "A*: rotate towards the goal orientation", axis: [-14.961816398473395, -9.942761015633105, 1.3089893206226908], amount_deg: 18.011882178082473, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-3.1666666666666665, 0, 0], amount_mm: 3.1666666666666665, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.999999999999999, 0], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.333333333333333, 0, 0], amount_mm: 6.333333333333333, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-3.1666666666666665, 0, 0], amount_mm: 3.1666666666666665, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.333333333333333, 0, 0], amount_mm: 6.333333333333333, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.999999999999999, -0.000000000000001469576158976824], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
