"""Optional check of `reductio export-osim` in OpenSim itself (not part of CI).

Loads OUT/fractured.osim with the OpenSim Python API, reads OUT/motion.mot and OUT/forces.sto
with OpenSim's own file adapters, sets the model's coordinates row by row, and compares every
muscle's OpenSim length (GeometryPath with wrapping) with the run's `NAME_mt_length_mm` in
RUN/timeseries.csv (first row of each time, as the export writes them).

    pip install opensim            # the OpenSim 4.6 wheel, CPython 3.11 on Linux
    python3 models/tools/opensim_playback_check.py OUT RUN

Prints the largest |OpenSim - reductio| length in mm and exits 1 if it exceeds 1e-3 mm.
"""

import csv
import math
import sys

import opensim as osim


def main(out, run):
    model = osim.Model(f"{out}/fractured.osim")
    state = model.initSystem()
    motion = osim.TimeSeriesTable(f"{out}/motion.mot")
    forces = osim.TimeSeriesTable(f"{out}/forces.sto")
    labels = list(motion.getColumnLabels())
    print(f"{out}/motion.mot: {motion.getNumRows()} rows, columns {labels}")
    print(f"{out}/forces.sto: {forces.getNumRows()} rows, {forces.getNumColumns()} columns")
    in_degrees = motion.getTableMetaDataAsString("inDegrees") == "yes"
    coords = model.getCoordinateSet()

    with open(f"{run}/timeseries.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    firsts = []
    for r in rows:
        if not firsts or firsts[-1]["time_s"] != r["time_s"]:
            firsts.append(r)
    assert len(firsts) == motion.getNumRows(), (len(firsts), motion.getNumRows())
    muscles = [h[: -len("_mt_length_mm")] for h in rows[0] if h.endswith("_mt_length_mm")]

    worst, where = 0.0, None
    times = motion.getIndependentColumn()
    for i in range(motion.getNumRows()):
        row = motion.getRowAtIndex(i)
        for j, label in enumerate(labels):
            c = coords.get(label)
            v = row[j]
            if in_degrees and c.getMotionType() == osim.Coordinate.Rotational:
                v = math.radians(v)
            c.setValue(state, v, False)
        model.realizePosition(state)
        for m in muscles:
            length = model.getMuscles().get(m).getLength(state) * 1e3
            d = abs(length - float(firsts[i][f"{m}_mt_length_mm"]))
            if d > worst:
                worst, where = d, (m, times[i])
    print(f"largest |OpenSim - reductio| musculotendon length: {worst:.3e} mm at {where}")
    return 0 if worst <= 1e-3 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
