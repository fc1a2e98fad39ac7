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
  - move: {label: "optimised move 1", translation_mm: [-13.385858651185107, 3.9896265137108826, 0.1869147504376234], rotation_deg: [13.407479807860975, -17.59245841194784, -3.368069366078426], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-19.961381517566362, 10.219439996639842, -5.919397260876736], rotation_deg: [0.002020187411844381, -0.009725245423740422, 0.011020648243888348], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [0.0017936492724239528, 0.06031615495106883, 0.017396989866910045], rotation_deg: [0.5628051252839035, -0.12586632402379339, 0.020182282690397426], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-0.6545534805209551, 5.730617334698207, 5.7150855205722], rotation_deg: [15.695423876480866, -2.3514964511379177, 0.3295039602626133], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
