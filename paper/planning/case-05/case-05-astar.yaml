# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-05-astar"
description: "astar path planned by `reductio plan` for case case-05"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [30, -18.000000000000004, 0.000000000000002204364238465236], rotation_deg: [25, 0.0000000000000003975693351829396, 10]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - rotate: {label: "A*: rotate towards the goal orientation", axis: [-24.93610089344588, -2.18162614071518, -9.840679584735396], amount_deg: 26.896237563558817, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-3.090909090909092, 0, 0], amount_mm: 3.090909090909092, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.181818181818181, 0, 0], amount_mm: 6.181818181818181, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.181818181818184, 0, 0], amount_mm: 6.181818181818184, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.999999999999999, 0], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.181818181818181, 0, 0], amount_mm: 6.181818181818181, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.181818181818184, 0, 0], amount_mm: 6.181818181818184, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.181818181818181, 0, 0], amount_mm: 6.181818181818181, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0.000000000000003469446951953614, 2.999999999999999, -0.000000000000002204364238465236], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
