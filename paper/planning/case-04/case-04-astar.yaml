# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-04-astar"
description: "astar path planned by `reductio plan` for case case-04"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [25, -15, 0.00000000000000183697019872103], rotation_deg: [9.999999999999998, 14.999999999999996, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - rotate: {label: "A*: rotate towards the goal orientation", axis: [-9.942761015633105, -14.961816398473395, 1.308989320622691], amount_deg: 18.011882178082473, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-2.9, 0, 0], amount_mm: 2.9, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.999999999999999, 0], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-8.700000000000001, 0, 0], amount_mm: 8.700000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.800000000000002, 0, 0], amount_mm: 5.800000000000002, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.8, 0, 0], amount_mm: 5.8, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.999999999999999, 0], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.8, 0, 0], amount_mm: 5.8, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.999999999999999, -0.00000000000000183697019872103], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
