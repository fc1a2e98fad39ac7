# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-06-optimize"
description: "optimize path planned by `reductio plan` for case case-06"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [30, -20, 0.0000000000000024492935982947065], rotation_deg: [-29.999999999999996, 19.999999999999996, 0]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-30.625460410798137, 6.919085095932875, -12.112160538564865], rotation_deg: [3.488087216184707, -3.0556545784280496, -4.315510503889703], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-0.00000043524361892366414, 0.0000017792048407488936, 0.0000005005466770235945], rotation_deg: [9.12848098224334, -9.121099923034725, 0.2667367163647216], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [0.04745457927910271, 0.15993891824733417, -0.12113801907785368], rotation_deg: [-0.0000008222754234713412, -0.0000023721757432152735, -0.0000007129686432966804], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-3.4219937332373442, 12.92097420661495, 12.23329805709604], rotation_deg: [16.50040828235883, -8.257759624447168, -0.4618329249766], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
