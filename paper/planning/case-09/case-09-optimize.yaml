# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-09-optimize"
description: "optimize path planned by `reductio plan` for case case-09"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [22, -16, 0.000000000000001959434878635765], rotation_deg: [-18, 0.0000000000000005963540027744094, 8.000000000000002]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-23.874967967097163, 8.889378243091151, -5.208802963672172], rotation_deg: [1.4685383304106887, -0.7016922350619437, -1.0132677186243957], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [0.0008038600303513638, -0.011993612173129102, 0.007793268755914087], rotation_deg: [-0.000000532806772943777, -0.0000021826335608045062, 0.0000009725741524982238], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [1.348081898462741, 0.23129742555691968, 2.0387514603826618], rotation_deg: [10.9161471493403, -0.02983242901702689, -7.624609242281567], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-3.473917791395928, 6.891317943525059, 3.1622582345335943], rotation_deg: [5.753257242823736, 1.450621890976628, 0.9731506032834233], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
