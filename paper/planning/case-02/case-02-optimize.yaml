# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-02-optimize"
description: "optimize path planned by `reductio plan` for case case-02"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [15, -12, 0.000000000000001469576158976824], rotation_deg: [14.999999999999998, 10, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-16.054764947858782, 3.3864650287152784, -0.7425207775188216], rotation_deg: [-0.2838279327831535, -0.36812588578410693, 0.16591937987639155], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-3.598071815759097, 3.473727689317232, -0.124903105588753], rotation_deg: [-3.9284095330435385, -6.891719723346636, 1.3863247120539917], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [0.3415723196527609, 3.418331446181363, 0.779505206327467], rotation_deg: [-2.521702055979176, -0.8694803027217534, -0.8578976618845725], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [0.3112644439651202, 1.7214758357861266, 0.08791867678010609], rotation_deg: [-8.155742217323239, -1.939545356181535, 0.0304670008740329], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
