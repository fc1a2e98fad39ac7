# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-05-baseline"
description: "baseline path planned by `reductio plan` for case case-05"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [30, -18.000000000000004, 0.000000000000002204364238465236], rotation_deg: [25, 0.0000000000000003975693351829396, 10]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - translate: {label: "stretch along the axis (-X)", axis: [-51.4921875, 0, 0], amount_mm: 51.4921875, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "translate normal to the axis", axis: [0, 18.000000000000004, -0.000000000000002204364238465236], amount_mm: 18.000000000000004, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - rotate: {label: "rotate to the goal orientation", axis: [-24.93610089344588, -2.18162614071518, -9.840679584735396], amount_deg: 26.896237563558817, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "shorten to the goal (+X)", axis: [17.492187500000004, 0, 0], amount_mm: 17.492187500000004, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
