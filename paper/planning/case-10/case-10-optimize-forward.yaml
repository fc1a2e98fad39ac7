# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-10-optimize-forward"
description: "optimize path planned by `reductio plan` for case case-10"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [28, -18.000000000000004, 0.000000000000002204364238465236], rotation_deg: [22.000000000000004, 12, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-27.739884703074043, 6.366027748960841, -1.7307060992900145], rotation_deg: [-1.3997241318155464, -0.9282297041144714, 0.22751791921860495], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-0.025968770047353484, 0.01397077331034488, 0.013108366437105659], rotation_deg: [-13.134547891297354, -6.857855171125753, -0.6700104083384979], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [-3.6342931349847127, 7.078310529965486, 0.7078290980196422], rotation_deg: [-0.014986196695584113, -0.012433226755995223, -0.011456793317458734], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-0.5998533918938915, 4.541690947763331, 1.0097686348332644], rotation_deg: [-7.551835704839107, -3.716856171279955, 2.7079787264027493], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
