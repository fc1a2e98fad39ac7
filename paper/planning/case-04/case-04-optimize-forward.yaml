# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-04-optimize-forward"
description: "optimize path planned by `reductio plan` for case case-04"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [25, -15, 0.00000000000000183697019872103], rotation_deg: [9.999999999999998, 14.999999999999996, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-20.865965907796284, 10.792615157027154, 0.00022063245942111038], rotation_deg: [-2.3646072381824115, -3.5583552465257053, 0.31112257202656096], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-4.305244068456842, 2.2268943114427064, -0.0001435100271908527], rotation_deg: [-6.039628431616176, -9.088289734698755, 0.7953314592870826], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [-1.1566383362122943, 0.5982734295819588, -0.000035158400216889954], rotation_deg: [-1.5243313471273516, -2.2937654523427713, 0.20064897320999367], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-2.672151687534581, 1.3822171019481806, -0.000041964032015204723], rotation_deg: [-0.014212496004652596, -0.021394671376627625, 0.001874901289417916], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
