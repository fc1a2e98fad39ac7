# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-07-optimize-forward"
description: "optimize path planned by `reductio plan` for case case-07"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [12, -12, 0.000000000000001469576158976824], rotation_deg: [25, 0.0000000000000003975693351829396, 10]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-11.711104514275442, -1.8528443759352613, -1.2579931188980034], rotation_deg: [-10.70481890287797, 5.149485773020016, -16.201568406083965], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-0.17428816059341865, 7.167830912322016, -2.4201152671096517], rotation_deg: [-3.4750247796746674, -8.686068490861144, 6.245033468470139], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [-4.650588314814296, 2.5406948216107286, 0.7044342682016613], rotation_deg: [4.593586672203754, 4.705341638893587, 5.425486130509967], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [0.5359809896831568, 4.144318642002517, 2.9736741178059924], rotation_deg: [-16.268730699370693, -1.7659681300560988, -4.5915099993174655], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
