# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-03-baseline-forward"
description: "baseline path planned by `reductio plan` for case case-03"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [20, -18.000000000000004, 0.000000000000002204364238465236], rotation_deg: [-19.999999999999996, 0.0000000000000001987846675914698, 5]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - translate: {label: "stretch along the axis (-X)", axis: [-31.6875, 0, 0], amount_mm: 31.6875, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "translate normal to the axis", axis: [0, 18.000000000000004, -0.000000000000002204364238465236], amount_mm: 18.000000000000004, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - rotate: {label: "rotate to the goal orientation", axis: [19.987254238949294, 0.8726623662246806, -4.949114212234604], amount_deg: 20.609357173467686, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "shorten to the goal (+X)", axis: [7.6875, 0, 0], amount_mm: 7.6875, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
