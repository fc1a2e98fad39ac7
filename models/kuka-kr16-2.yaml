# A 6-axis serial industrial arm holding the distal fragment instead of the Stewart platform:
# a KUKA KR 16-2 (16 kg rated payload, 1610 mm reach), standing on the floor lateral of the
# patient's thigh, gripping the distal fragment through a fixing support on Schanz screws.
#
# Serial industrial robots have reduced femoral fractures: the REPOROBO project (a
# repositioning industrial robot applying up to 300 N) and Westphal et al.'s telemanipulated
# reduction of femoral shaft fractures (Experimental Robotics, doi 10.1007/978-3-540-77457-0_15);
# see ../shared/reference/literature.md. Neither gives a set-up we could copy; the placement
# below is ours and is explained beside each number.
#
# Kinematics: standard (distal) Denavit-Hartenberg, T(i-1, i) = Rz(q_i + offset_i) Tz(d_i)
# Tx(a_i) Rx(alpha_i) (src/mechanics/serial.rs). The DH numbers and the joint ranges are those
# of the KR 16-2 model in ARTE, A Robotics Toolbox for Education (A. Gil, Universidad Miguel
# Hernandez; robots/KUKA/KR16_2/parameters.m), which are the lengths of KUKA's KR 16-2
# specification drawing (675, 260, 680, 35, 670, 115 mm). The joint values q are ARTE's DH
# coordinates; by ARTE's range table they relate to the controller's axis values as
# q2 = A2 + 90 deg and q3 = A3 - 90 deg (q1, q4, q5, q6 as A1, A4, A5, A6).
name: kuka-kr16-2
description: >-
  KUKA KR 16-2 six-axis arm (standard DH after ARTE's KR16_2 model), base on the floor 900 mm
  lateral of the distal fragment and 950 mm below the bone, holding the fragment through a
  fixing support 250 mm long ending on Schanz screws 100 mm distal of the fracture.
source: "DH parameters and joint ranges: ARTE robotics toolbox (A. Gil), robots/KUKA/KR16_2/parameters.m, after KUKA's KR 16-2 specification; base, tool and moving body chosen for reductio (explained in the file)."
serial:
  convention: standard-dh
  links:
    # Link 1: axis 1 vertical; the shoulder (axis 2) 675 mm above the floor plate and 260 mm
    # out from axis 1.
    - {a_mm: 260, alpha_deg: -90, d_mm: 675, theta_offset_deg: 0}
    # Link 2: upper arm, 680 mm from axis 2 to axis 3. ARTE's theta = q2 - 90 deg.
    - {a_mm: 680, alpha_deg: 0, d_mm: 0, theta_offset_deg: -90}
    # Link 3: the 35 mm elbow offset (ARTE writes it as a = -35 mm).
    - {a_mm: -35, alpha_deg: -90, d_mm: 0, theta_offset_deg: 0}
    # Link 4: forearm, 670 mm from axis 3 to the wrist centre (axes 4, 5, 6 meet there:
    # a spherical wrist, so the inverse kinematics is closed-form).
    - {a_mm: 0, alpha_deg: 90, d_mm: 670, theta_offset_deg: 0}
    - {a_mm: 0, alpha_deg: -90, d_mm: 0, theta_offset_deg: 0}
    # Link 6: wrist centre to the mounting flange, 115 mm.
    - {a_mm: 0, alpha_deg: 0, d_mm: 115, theta_offset_deg: 0}
  # KUKA's ranges in these coordinates (ARTE): A1 +-185, A2 -155..+35 (q2 -65..125),
  # A3 -130..+154 (q3 -220..64), A4 +-350, A5 +-130, A6 +-350 deg.
  joint_range_deg:
    - [-185, 185]
    - [-65, 125]
    - [-220, 64]
    - [-350, 350]
    - [-130, 130]
    - [-350, 350]
  # KUKA's specification gives the rated payload (16 kg) and axis speeds, not joint torque
  # limits; none are declared, so no torque limit is checked (summary.json writes null).
  # Branch of the inverse kinematics: the usual working posture, wrist centre in front of
  # axis 1, elbow up; the wrist sign keeps axis 5 away from its singular q5 = 0 along the
  # whole Table 1 path (see `reductio show`).
  configuration: {shoulder: front, elbow: up, wrist: negative}
  # The robot's base frame 0 (z up, x towards the patient) in B. B's origin is the fracture
  # site on the bone axis, X superior, Y lateral, Z anterior (up, supine patient). The base
  # stands 100 mm distal of the fracture (under the fixing screws, so the arm works in the
  # plane x = -100 mm), 1265 mm lateral (the wrist centre is then 900 mm out from axis 1,
  # about 56% of the 1610 mm reach: well inside the workspace, elbow bent), on the floor
  # 950 mm below the bone (an operating table at about 800 mm plus the thigh). x0 = -Y of B
  # (towards the patient): rotation -90 deg about Z.
  base: {position_mm: [-100, 1265, -950], rotation_deg: [0, 0, -90]}
  # The fragment frame A in the flange frame F. The flange faces the thigh: its axis z_F is
  # -Y of A (pointing medially), x_F = X of A, y_F = Z of A, so A in F is Rx(-90 deg). The
  # fixing support is 250 mm long (the flange 250 mm lateral of the bone axis, as the
  # hexapod's support arm) and holds Schanz screws 100 mm distal of the fracture: A's origin
  # is at (100, 0, 250) mm in F.
  tool: {position_mm: [100, 0, 250], rotation_deg: [-90, 0, 0]}
moving_body:
  # What the arm carries, in A: fixing support 1.0 kg halfway along its 250 mm, at
  # (-100, 125, 0) mm; distal fragment with its soft tissue 1.5 kg at (-70, 0, 0) (as the
  # hexapod files); the Schanz screws (about 0.1 kg) are neglected. Weighted mean:
  # (-82, 50, 0) mm. The arm's own links are not part of it: their weight is the robot's
  # (its gravity compensation), and the joint torques reported are the fragment load's.
  mass_kg: 2.5
  com_mm: [-82, 50, 0]
  # About the centre of mass, in A's axes, parts at d = (position - com): support
  # (-18, 75, 0) mm, fragment (12, -50, 0) mm. Own moments: the support a 1.0 kg bar of
  # 250 mm along Y, m L^2/12 = 0.0052 about X and Z; the fragment a 1.5 kg rod of 200 mm
  # along X and 15 mm radius, 0.005 about Y and Z and m r^2/2 = 0.0002 about X. Parallel
  # axis, sum m (|d|^2 E - d d^T): Ixx = 0.0052 + 0.0002 + 0.0056 + 0.0038 = 0.0148,
  # Iyy = 0.005 + 0.0003 + 0.0002 = 0.0056 (rounded up), Izz = 0.0052 + 0.005 + 0.0060 + 0.0040 = 0.0202,
  # Ixy = -sum m dx dy = 0.00135 + 0.0009 = 0.0023 (rounded).
  inertia_kg_m2:
    - [0.0148, 0.0023, 0.0]
    - [0.0023, 0.0056, 0.0]
    - [0.0, 0.0, 0.0202]
  parts: "fixing support 1.0 kg, distal fragment 1.5 kg (the arm's links are not carried)"
# The arm's geometric Jacobian mixes m (translation rows) and 1 (rotation rows); its 2-norm
# condition number is 9.7 at the start pose (`reductio show`) and at most 9.7 along the Table 1
# path (q5 stays within -50..-33 deg); it grows without bound towards the wrist singularity
# q5 = 0. 1000, as in the hexapod files.
max_jacobian_condition: 1000
