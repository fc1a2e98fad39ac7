# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-10-baseline-forward"
description: "baseline path planned by `reductio plan` for case case-10"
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
  - translate: {label: "stretch along the axis (-X)", axis: [-38.60156250000001, 0, 0], amount_mm: 38.60156250000001, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "translate normal to the axis", axis: [0, 18.000000000000004, -0.000000000000002204364238465236], amount_mm: 18.000000000000004, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - rotate: {label: "rotate to the goal orientation", axis: [-21.91912567705496, -11.85198723162271, 2.3037929419791143], amount_deg: 25.024490678225412, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "shorten to the goal (+X)", axis: [6.601562500000002, 0, 0], amount_mm: 6.601562500000002, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
