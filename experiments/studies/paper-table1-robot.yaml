# The robot's build tolerances on the paper experiment (Table 1 path, inverse dynamics): how much
# the rod forces move when the hexapod's joints are not where its drawing puts them.
# `reductio montecarlo experiments/studies/paper-table1-robot.yaml --samples 200 --out out/robot`
# `reductio sensitivity experiments/studies/paper-table1-robot.yaml --out out/robot-local`
# Spreads are assumptions, not measurements: each base and platform joint within about a
# millimetre of its nominal position (sd 0.3 mm, truncated at 1 mm, independently per leg and
# axis), and the rings' radii within 1 % (a shared factor per ring on the joints' Y, Z
# coordinates). Each patient's leg kinematics are computed from its own joints (the general
# path); the muscles do not depend on the robot.
name: paper-table1-robot
experiment: ../paper-table1.yaml
seed: 2015
parameters:
  - {name: base-x, parameter: base_joint_x, draw: per-joint,
     offset: {normal: {mean: 0, sd: 0.3, min: -1, max: 1}}}
  - {name: base-y, parameter: base_joint_y, draw: per-joint,
     offset: {normal: {mean: 0, sd: 0.3, min: -1, max: 1}}}
  - {name: base-z, parameter: base_joint_z, draw: per-joint,
     offset: {normal: {mean: 0, sd: 0.3, min: -1, max: 1}}}
  - {name: platform-x, parameter: platform_joint_x, draw: per-joint,
     offset: {normal: {mean: 0, sd: 0.3, min: -1, max: 1}}}
  - {name: platform-y, parameter: platform_joint_y, draw: per-joint,
     offset: {normal: {mean: 0, sd: 0.3, min: -1, max: 1}}}
  - {name: platform-z, parameter: platform_joint_z, draw: per-joint,
     offset: {normal: {mean: 0, sd: 0.3, min: -1, max: 1}}}
  - {name: base-radius, parameter: base_radius, factor: {uniform: {min: 0.99, max: 1.01}}}
  - {name: platform-radius, parameter: platform_radius, factor: {uniform: {min: 0.99, max: 1.01}}}
limits:
  - leg-force: {name: "a rod force above 300 N", max_n: 300}
