# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-01-optimize"
description: "optimize path planned by `reductio plan` for case case-01"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [10, -10, 0.0000000000000012246467991473533], rotation_deg: [10, 0.00000000000000024848083448933725, 5.000000000000001]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-3.959097423019822, 2.330749635705661, 0.5435569789702288], rotation_deg: [-5.196380856037032, 0.11989370478724183, 2.948887399826247], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-11.713196921511383, 0.7958758506858236, -6.32003879528142], rotation_deg: [-0.287434167992746, 0.6920427075741907, 1.2935344819972312], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [0.8769909435267682, 4.108971672607327, 1.4199183633966297], rotation_deg: [-2.1712093513362083, -0.3851383512712629, -6.600692743841414], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [0.795303401004437, 2.7644028410011887, 4.35656345291456], rotation_deg: [-2.4419050102379125, -1.3254463068181042, -2.5281727994303034], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
