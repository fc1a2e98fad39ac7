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
  - move: {label: "optimised move 1", translation_mm: [-26.457469221313467, 12.968219413081044, 0.06054021920934406], rotation_deg: [-3.5442131488795003, -5.635025056933006, -0.2695485411338414], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-0.12551475578111018, 0.012224399470372061, -0.08601677223695736], rotation_deg: [-3.990406689269442, -6.347690296669216, -0.1611004129080965], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [-2.3873082135830437, 1.9894724729100435, 0.031989233783277816], rotation_deg: [-2.3089944567899234, -2.501954382055628, 1.5491406750049623], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-0.029707809322378556, 0.03008371453853914, -0.006512680755666358], rotation_deg: [-0.2916085937946937, -0.3552359397805202, 0.11314703955219661], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
