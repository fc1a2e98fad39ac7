# Benchmark case 03 of experiments/planning (see README.md in this folder).
name: case-03
description: "Oblique (60 deg) femoral shaft fracture, fragments slid along the fracture plane: shortening 20 mm, translation 18 mm, angulation 5 deg, rotation -20 deg"
source: "Displacement chosen to span the clinical ranges of the planning benchmark (shortening 10-30 mm, translation 5-20 mm, angulation 5-20 deg, rotation 10-30 deg); shaft 27 mm across (adult femoral shaft 25-30 mm)."
robot: ../../models/hexapod-default.yaml
model: ../../models/femur-lower-middle-8b-calibrated.yaml
gravity_m_s2: [0, 0, -9.81]
displacement:
  shortening_mm: 20
  translation_mm: 18
  translation_direction_deg: 180
  angulation_deg: 5
  angulation_axis_deg: 90
  rotation_deg: -20
fragments:
  shaft_radius_mm: 13.5
  end_length_mm: 80
  fracture: {oblique: {angle_deg: 60, direction_deg: 0}}
goal: {gap_mm: 4}
constraints:
  clearance_mm: 1
objectives: {peak_muscle_force_per_n: 1, peak_rod_force_per_n: 0, path_length_per_mm: 0.1, duration_per_s: 0}
