# Written by `reductio plan`: a planned reduction path, replayed by `reductio run`.
name: "case-03-optimize-forward"
description: "optimize path planned by `reductio plan` for case case-03"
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
  - move: {label: "optimised move 1", translation_mm: [-15.402295158046895, 8.610285210628213, -2.2409551450961], rotation_deg: [0.0002459154775866478, 0.00031327059750410336, 0.000038711911818277766], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 2", translation_mm: [-3.0731011656007676, 1.9399359321460394, 0.17037970829348725], rotation_deg: [0.3085668673906638, 0.060759662528751486, -0.2128724632801736], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 3", translation_mm: [-5.4390784624137565, 7.343065781133132, 2.03593843432146], rotation_deg: [17.337185644765324, 0.8184159243872831, -4.538188344535082], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
  - move: {label: "optimised move 4", translation_mm: [-0.08552521393858162, 0.1067130760926176, 0.03463700248115048], rotation_deg: [2.3354631937276626, -0.0884160837917414, -0.23540983186287429], speed_mm_s: 5, speed_deg_s: 8, profile: {trapezoidal: {accel_time_s: 0.5}}}
