# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-08-astar"
description: "astar path planned by `reductio plan` for case case-08"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [18.000000000000004, -14, 0.0000000000000017145055188062946], rotation_deg: [12, 19.999999999999993, 0.00000000000000042308444951971]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - rotate: {label: "A*: rotate towards the goal orientation", axis: [-11.877727474309026, -19.926540713881593, 2.0943638232228916], amount_deg: 23.292354853040536, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-3.1428571428571432, 0, 0], amount_mm: 3.1428571428571432, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.8000000000000003, 0], amount_mm: 2.8000000000000003, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-3.1428571428571432, 0, 0], amount_mm: 3.1428571428571432, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.7999999999999985, 0], amount_mm: 2.7999999999999985, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.285714285714285, 0, 0], amount_mm: 6.285714285714285, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.8000000000000003, 0], amount_mm: 2.8000000000000003, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.285714285714285, 0, 0], amount_mm: 6.285714285714285, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.8000000000000003, 0], amount_mm: 2.8000000000000003, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-3.142857142857145, 0, 0], amount_mm: 3.142857142857145, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.8000000000000003, -0.0000000000000017145055188062946], amount_mm: 2.8000000000000003, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
