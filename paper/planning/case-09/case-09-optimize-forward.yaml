# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-09-optimize-forward"
description: "optimize path planned by `reductio plan` for case case-09"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [22, -16, 0.000000000000001959434878635765], rotation_deg: [-18, 0.0000000000000005963540027744094, 8.000000000000002]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-18.05045416774739, -1.0313599491403418, -1.1051973697915856], rotation_deg: [-1.7309273253298785, 2.033709723212896, -3.322676810728961], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-10.063516765989263, 0.8024177713587439, -5.074139012371963], rotation_deg: [2.3851001361932656, 1.995707691211068, 2.84023712422544], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [1.014320142634106, 14.838336250898687, -1.4777226054021242], rotation_deg: [9.613126836885952, -2.191811350370737, -6.505327200728015], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [1.099650791102547, 1.3906059268829123, 7.657058987565671], rotation_deg: [7.510016226115011, -0.8849942678488846, -1.5740728306830463], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
