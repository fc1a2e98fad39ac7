"""OpenSim 4.6 reference lengths of bfsh_r over BF_at_gastroc_r (quadrant +y) at a flexed knee.

The only wrap object of the Rajagopal 2016 crossing muscles with a quadrant is BF_at_gastroc_r
(`+y`, on the tibia, for bfsh_r), and it touches the path at none of the 55 poses of
../shared/data/rajagopal2016/ (knee extended). With the knee flexed it does: from about 73 deg
at the neutral pose. This script writes OpenSim's bfsh_r length at knee 74 deg (near the
transition) and 90 deg, over single-axis poses of the distal fragment, as the reference of
tests/wrap_quadrant.rs.

    reductio export-osim tests/data/bfsh-quadrant/bfsh-knee74.yaml --osim ../data/Rajagopal2016.osim --out OUT
    python3 models/tools/opensim_quadrant_reference.py OUT/fractured.osim > tests/data/bfsh-quadrant/opensim-lengths.csv

Needs the OpenSim Python package (`pip install opensim`); not part of CI.
"""

import math
import sys

import opensim as osim

model = osim.Model(sys.argv[1])
state = model.initSystem()
coords = model.getCoordinateSet()
muscle = model.getMuscles().get("bfsh_r")
path = muscle.getGeometryPath()
names = ["tx", "ty", "tz", "rx", "ry", "rz"]
print("knee_deg,tx_mm,ty_mm,tz_mm,rx_deg,ry_deg,rz_deg,bfsh_r_mt_length_mm,opensim_path_points")
for knee in [74, 90]:
    coords.get("knee_angle_r").setValue(state, math.radians(knee), False)
    for k in range(6):
        for v in range(-30, 31, 5):
            q = [0.0] * 6
            q[k] = float(v)
            for name, x in zip(names, q):
                value = x / 1000.0 if name[0] == "t" else math.radians(x)
                coords.get(f"fracture_{name}_r").setValue(state, value, False)
            model.realizePosition(state)
            length = muscle.getLength(state) * 1e3
            points = path.getCurrentPath(state).getSize()
            print(f"{knee},{','.join(f'{x:g}' for x in q)},{length:.6f},{points}")
