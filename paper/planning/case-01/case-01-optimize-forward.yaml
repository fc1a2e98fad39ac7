# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-01-optimize-forward"
description: "optimize path planned by `reductio plan` for case case-01"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [10, -10, 0.0000000000000012246467991473533], rotation_deg: [10, 0.00000000000000024848083448933725, 5.000000000000001]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-8.326835572274021, 3.33653062730002, 0.8504094214432844], rotation_deg: [-3.9952885229049993, -1.1576224267835493, -4.4277682215441905], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-1.5466387777152095, 1.7728030067879572, -0.3792844592186759], rotation_deg: [-0.00579419985263242, -0.00010837409326971854, -0.002881052361804506], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [-0.018140107663742328, 0.1113472219466654, -0.006704508901637311], rotation_deg: [-4.627741852424263, 0.9473780201702335, -0.8590668461090235], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-4.108385542347028, 4.779319143965358, -0.4644204533229724], rotation_deg: [-1.3233939095540985, 0.00034638052908244314, 0.21939373752916214], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
