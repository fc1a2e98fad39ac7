# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-06-astar"
description: "astar path planned by `reductio plan` for case case-06"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [30, -20, 0.0000000000000024492935982947065], rotation_deg: [-29.999999999999996, 19.999999999999996, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - translate: {label: "A*: translate +X", axis: [6.181818181818184, 0, 0], amount_mm: 6.181818181818184, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - rotate: {label: "A*: rotate towards the goal orientation", axis: [29.69196764251558, -19.53913336403883, -5.235495005698211], amount_deg: 35.92772025966271, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.8571428571428568, 0], amount_mm: 2.8571428571428568, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-3.0909090909090957, 0, 0], amount_mm: 3.0909090909090957, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.8571428571428568, 0], amount_mm: 2.8571428571428568, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.181818181818181, 0, 0], amount_mm: 6.181818181818181, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.8571428571428585, 0], amount_mm: 2.8571428571428585, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-9.272727272727273, 0, 0], amount_mm: 9.272727272727273, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.8571428571428568, 0], amount_mm: 2.8571428571428568, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.181818181818181, 0, 0], amount_mm: 6.181818181818181, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.8571428571428568, 0], amount_mm: 2.8571428571428568, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-9.272727272727277, 0, 0], amount_mm: 9.272727272727277, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.8571428571428585, 0], amount_mm: 2.8571428571428585, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.181818181818181, 0, 0], amount_mm: 6.181818181818181, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0.000000000000003469446951953614, 2.8571428571428568, -0.0000000000000024492935982947065], amount_mm: 2.8571428571428568, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
