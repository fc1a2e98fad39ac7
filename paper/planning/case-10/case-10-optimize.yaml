# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-10-optimize"
description: "optimize path planned by `reductio plan` for case case-10"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [28, -18.000000000000004, 0.000000000000002204364238465236], rotation_deg: [22.000000000000004, 12, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-28.413463102264682, 8.3071105568089, 0.5673115632642222], rotation_deg: [-7.190509349291796, -2.759256894754419, -0.6674930156053652], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-0.01128489747961349, 0.004269364315417565, -0.004816125771475092], rotation_deg: [-4.18684859794857, -1.8808077808160517, -0.3200020206550359], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [-0.7781815145473103, 1.4814172286894602, -0.38828351547133994], rotation_deg: [-0.00018629649289816965, -0.0001636021494713826, 0.00002899067123651151], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-2.7970704857083923, 8.207202850186226, -0.17421192202140934], rotation_deg: [-10.75592878965933, -6.762902022642358, 3.544331352709099], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.4999999999999999}}}
