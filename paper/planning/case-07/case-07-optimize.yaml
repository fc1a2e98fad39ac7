# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-07-optimize"
description: "optimize path planned by `reductio plan` for case case-07"
robot: "../../../models/hexapod-default.yaml"
model: "../../../models/femur-lower-middle-8b-calibrated.yaml"
analysis: inverse
gravity_m_s2: [0, 0, -9.81]
start_pose: {translation_mm: [12, -12, 0.000000000000001469576158976824], rotation_deg: [25, 0.0000000000000003975693351829396, 10]}
pivot_in_platform_mm: [0, 0, 0]   # the distal fragment's fracture centre
sample_rate_hz: 100
outputs: {figures: false}
actions:
  - move: {label: "optimised move 1", translation_mm: [-14.786037134756493, -6.398927338556151, -3.821164732678267], rotation_deg: [-17.811049044656368, 1.003276911287142, 1.9828476527841767], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-2.4414264442584357, 1.1757526179973568, -1.5985038632791755], rotation_deg: [-0.05596824723339273, -2.530546985774394, -0.4208297483013126], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [2.4324577321115197, 7.750465729783482, 0.7689017597667501], rotation_deg: [10.681850403837378, -0.3930692433510821, -8.6836847727704], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-1.204994153096592, 9.472708990775311, 4.650766836190691], rotation_deg: [-17.680867179632305, -0.5816516995389063, -2.320094700577527], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
