# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-02-baseline"
description: "baseline path planned by `reductio plan` for case case-02"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [15, -12, 0.000000000000001469576158976824], rotation_deg: [14.999999999999998, 10, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - translate: {label: "stretch along the axis (-X)", axis: [-20.796875, 0, 0], amount_mm: 20.796875, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "translate normal to the axis", axis: [0, 12, -0.000000000000001469576158976824], amount_mm: 12, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - rotate: {label: "rotate to the goal orientation", axis: [-14.961816398473395, -9.942761015633105, 1.3089893206226908], amount_deg: 18.011882178082473, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - translate: {label: "shorten to the goal (+X)", axis: [1.7968749999999998, 0, 0], amount_mm: 1.7968749999999998, speed_mm_s: 5, profile: {trapezoidal: {accel_time_s: 0.5}}}
