# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-05-optimize-forward"
description: "optimize path planned by `reductio plan` for case case-05"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: forward
forward:
  drive: {prescribed-legs: {baumgarte_rate_rad_s: 50}}
  solver: {kind: bdf, rtol: 1.0e-8, atol: 1.0e-10}
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [30, -18.000000000000004, 0.000000000000002204364238465236], rotation_deg: [25, 0.0000000000000003975693351829396, 10]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-32.612909229979714, -1.7545774923458344, 4.113425574709202], rotation_deg: [-8.370707598848727, -0.9305264631719776, -1.460314772874799], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-2.1850804402352155, 0.007265395834066268, -2.1920065361429337], rotation_deg: [-11.583729305117917, 0.9161610085160076, -3.091092122080394], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [2.4062923464696873, 6.881069228760923, -4.257503458577639], rotation_deg: [-3.8632157150041238, -2.246500235159736, -4.693235033971851], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-1.608302676254763, 12.866242867750847, 2.3360844200113675], rotation_deg: [-1.2265965761995974, -0.6559482786643464, -0.2707913661692145], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
