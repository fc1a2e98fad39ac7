# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-03-astar-forward"
description: "astar path planned by `reductio plan` for case case-03"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [20, -18.000000000000004, 0.000000000000002204364238465236], rotation_deg: [-19.999999999999996, 0.0000000000000001987846675914698, 5]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - rotate: {label: "A*: rotate towards the goal orientation", axis: [9.993627119474647, 0.4363311831123404, -2.474557106117302], amount_deg: 10.304678586733843, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - rotate: {label: "A*: rotate towards the goal orientation", axis: [9.993627119474645, 0.4363311831123403, -2.4745571061173024], amount_deg: 10.304678586733841, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-2.999999999999999, 0, 0], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-6.000000000000002, 0, 0], amount_mm: 6.000000000000002, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.999999999999999, 0], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.999999999999998, 0, 0], amount_mm: 5.999999999999998, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-3.0000000000000027, 0, 0], amount_mm: 3.0000000000000027, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 3.000000000000001, 0], amount_mm: 3.000000000000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate -X", axis: [-5.999999999999998, 0, 0], amount_mm: 5.999999999999998, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "A*: translate +Y", axis: [0, 2.999999999999999, -0.000000000000002204364238465236], amount_mm: 2.999999999999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
