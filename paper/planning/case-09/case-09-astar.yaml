# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-09-astar"
description: "astar path planned by `reductio plan` for case case-09"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [22, -16, 0.000000000000001959434878635765], rotation_deg: [-18, 0.0000000000000005963540027744094, 8.000000000000002]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - rotate: {label: "A*: rotate towards the goal orientation", axis: [17.97065076498448, 1.2566303165455706, -7.93405156447618], amount_deg: 19.684323277605092, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-2.888888888888889, 0, 0], amount_mm: 2.888888888888889, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.1999999999999997, 0], amount_mm: 3.1999999999999997, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.777777777777778, 0, 0], amount_mm: 5.777777777777778, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.1999999999999997, 0], amount_mm: 3.1999999999999997, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.777777777777778, 0, 0], amount_mm: 5.777777777777778, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.2000000000000015, 0], amount_mm: 3.2000000000000015, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.777777777777778, 0, 0], amount_mm: 5.777777777777778, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.1999999999999997, 0], amount_mm: 3.1999999999999997, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.777777777777778, 0, 0], amount_mm: 5.777777777777778, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.1999999999999997, -0.000000000000001959434878635765], amount_mm: 3.1999999999999997, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
