# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-01-baseline-forward"
description: "baseline path planned by `reductio plan` for case case-01"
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
  - translate: {label: "stretch along the axis (-X)", axis: [-18.3515625, 0, 0], amount_mm: 18.3515625, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "translate normal to the axis", axis: [0, 10, -0.0000000000000012246467991473533], amount_mm: 10, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - rotate: {label: "rotate to the goal orientation", axis: [-9.993646549578727, -0.43633203144900573, -4.9872979408322395], amount_deg: 11.177499619781015, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "shorten to the goal (+X)", axis: [4.351562499999999, 0, 0], amount_mm: 4.351562499999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
