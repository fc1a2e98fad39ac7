# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-06-baseline-forward"
description: "baseline path planned by `reductio plan` for case case-06"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [30, -20, 0.0000000000000024492935982947065], rotation_deg: [-29.999999999999996, 19.999999999999996, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - translate: {label: "stretch along the axis (-X)", axis: [-56.04687499999999, 0, 0], amount_mm: 56.04687499999999, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "translate normal to the axis", axis: [0, 20, -0.0000000000000024492935982947065], amount_mm: 20, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - rotate: {label: "rotate to the goal orientation", axis: [29.69196764251558, -19.53913336403883, -5.235495005698209], amount_deg: 35.92772025966271, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "shorten to the goal (+X)", axis: [22.046875, 0, 0], amount_mm: 22.046875, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
