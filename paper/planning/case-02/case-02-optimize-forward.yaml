# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-02-optimize-forward"
description: "optimize path planned by `reductio plan` for case case-02"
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
  - move: {label: "optimised move 1", translation_mm: [-11.575962826844407, 6.081931951980356, -0.9948378529876407], rotation_deg: [-5.783277861898942, -3.4593319483760125, -0.27916525041525564], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-6.441465153280872, 4.24978161242304, 2.0080084702486056], rotation_deg: [-0.397639504074133, -0.4451879529885713, -0.0873695692019269], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [0.000002177152869011628, 0.0000012840909167140951, -0.00001245929812251044], rotation_deg: [-5.973360832366026, -5.003979666069242, 1.912307639053577], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-0.9825741970275877, 1.6682851515056878, -1.013158157962844], rotation_deg: [-2.8568022960648203, -0.9790215609033179, -0.2844914543743552], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
