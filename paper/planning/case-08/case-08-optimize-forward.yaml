# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-08-optimize-forward"
description: "optimize path planned by `reductio plan` for case case-08"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [18.000000000000004, -14, 0.0000000000000017145055188062946], rotation_deg: [12, 19.999999999999993, 0.00000000000000042308444951971]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-15.37667394011529, 6.181900380546684, -3.4038290827932323], rotation_deg: [-1.4603175901610346, -2.1738557453568403, 0.6936121225744866], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-0.6829612198529216, 0.2806047039803118, -0.03128663771214324], rotation_deg: [-0.8291750670134516, -1.341619475041358, 1.15366115149927], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [-2.735332059514667, 2.438922884533249, 0.6092033180944436], rotation_deg: [-2.9348780153697773, -3.379598507531492, -0.6314430907240207], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-3.205032780517121, 5.0985720309397555, 2.82591240241093], rotation_deg: [-6.520007285642734, -13.102449541740732, 1.0737888432263665], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
