# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-09-baseline-forward"
description: "baseline path planned by `reductio plan` for case case-09"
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
  - translate: {label: "stretch along the axis (-X)", axis: [-34.8046875, 0, 0], amount_mm: 34.8046875, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "translate normal to the axis", axis: [0, 16, -0.000000000000001959434878635765], amount_mm: 16, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - rotate: {label: "rotate to the goal orientation", axis: [17.970650764984484, 1.2566303165455708, -7.93405156447618], amount_deg: 19.684323277605095, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "shorten to the goal (+X)", axis: [8.804687500000002, 0, 0], amount_mm: 8.804687500000002, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
