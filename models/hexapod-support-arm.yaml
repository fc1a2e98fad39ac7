# The robot as Li et al. 2015 built it (Sec. 2.1, Fig. 1): the distal fragment is held by Schanz
# screws in a fixing support, the support is joined by a fast connector to the moving platform of
# the Stewart mechanism, and the proximal fragment is fixed to the robot's body. So the bone is at
# the end of a support arm, beside the platform, not on its axis.
#
# The platform itself is the ring hexapod of models/hexapod-default.yaml, unchanged (same
# generator, same joints relative to its own axis); `fixing_support` places its frame S relative
# to the bone: S is the ring's frame (its axis along X, parallel to the bone), with origin
# offset_mm from the fracture site, in B. The paper gives no dimensions; every number below is
# ours and is explained beside it.
name: support-arm-hexapod
description: >-
  Ring hexapod of hexapod-default.yaml placed lateral of the thigh (+Y), its axis parallel to the
  femur, holding the distal fragment through a 250 mm fixing-support arm; strokes widened to
  cover every Table 1 action and the offsets that reductio calibrate may fit.
source: "Chosen for reductio from the description in Li et al. 2015, Sec. 2.1 (no dimensions given); mass properties estimated below."
geometry:
  generator:
    base_radius_mm: 150         # as hexapod-default.yaml: the platform is unchanged
    platform_radius_mm: 130
    base_half_angle_deg: 10
    platform_half_angle_deg: 10
    base_axial_mm: 100          # base joint plane, 100 mm proximal in S
    platform_axial_mm: -100     # platform joint plane, 100 mm distal in S
fixing_support:
  # S's origin 250 mm lateral of the fracture site (+Y): the ring's near edge is then 100 mm
  # from the bone axis, clearing the lateral soft tissue of an adult thigh (radius about 80 mm)
  # by about 20 mm. Z = 0: the robot beside the thigh at the bone's height (patient supine).
  # This is the nominal value; the identified reproduction fits a factor on it, within
  # [0.4, 2.0] (100-500 mm; see experiments/paper-table1.yaml), and writes the fitted robot as a
  # separate file.
  offset_mm: [0, 250, 0]
  # The ring's axis parallel to the bone (the paper's robot X is the bone's axial direction).
  rotation_deg: [0, 0, 0]
legs:
  # At the reduced pose every leg is 222 mm long (as in the ring robot). The Table 1 rotations
  # swing the platform about the bone: 30 deg about Z or X at a 250 mm arm moves the ring centre by
  # 2 x 250 sin 15 = 129 mm. Over both readings of Table 1 (`sequence: cumulative` and
  # `independent`) and support offsets from 100 to 500 mm, the legs stay within 202-633 mm
  # (measured with `reductio run` at 20 samples/s on the Rajagopal muscles); the stroke covers
  # that with about 20-30 mm of margin at each end. A real robot would need telescopic legs of
  # this range (or a re-planned path).
  min_length_mm: 180
  max_length_mm: 660
  max_force_n: 1500             # as hexapod-default.yaml
moving_body:
  # As hexapod-default.yaml, in A (the bone frame), for the nominal 250 mm offset: moving ring
  # 2.5 kg at S's origin (0, 250, 0) minus the ring's 100 mm platform plane -> (-100, 250, 0);
  # fixing support 1.0 kg halfway along the arm (-50, 125, 0); distal fragment with its soft tissue
  # 1.5 kg at (-70, 0, 0). Weighted mean: (-81, 150, 0) mm. The shank and foot rest on the leg
  # holder (not carried by the robot, a declared simplification).
  mass_kg: 5.0
  com_mm: [-81, 150, 0]
  # About the centre of mass, in A's axes, parts at d = (position - com): ring (-19, 100, 0) mm,
  # support (31, -25, 0), fragment (11, -150, 0). Own moments: ring m r^2/2 = 0.0211 about X and
  # m r^2/4 = 0.0106 about Y and Z (r = 0.13 m); fragment a 0.2 m rod along X, m L^2/12 = 0.005
  # about Y and Z; support a point mass. Parallel axis, sum m (|d|^2 E - d d^T):
  # Ixx = 0.0211 + 0.0594 = 0.081, Iyy = 0.0106 + 0.005 + 0.0020 = 0.018,
  # Izz = 0.0106 + 0.005 + 0.0614 = 0.077, Ixy = -sum m dx dy = 0.008 (rounded).
  inertia_kg_m2:
    - [0.081, 0.008, 0.0]
    - [0.008, 0.018, 0.0]
    - [0.0, 0.0, 0.077]
  parts: "moving ring 2.5 kg, fixing support 1.0 kg, distal fragment 1.5 kg"
max_jacobian_condition: 1000
