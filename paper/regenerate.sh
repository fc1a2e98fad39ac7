#!/usr/bin/env sh
# Regenerate the reproduction report (run from the repository root after `sh models/regenerate.sh`,
# or on the committed models): the feasibility map, then paper/README.md with the identified
# reproduction (experiments/paper-table1.yaml) and every variant side by side. The committed
# paper/ is this script's output byte for byte (.ci/run checks that git stays clean).
# `reductio report` exits 0 when it wrote the report, whatever the checks say. Last, the global
# sensitivity of the peak forces (paper/sensitivity/, 4096 patients, about 30 s on 2 cores),
# and the planning benchmark (paper/planning/, every planner on every case, a few minutes on 2
# cores). `reductio plan` exits 1 there, documented: the clinical baseline breaks the traction
# limit in 9 of the 10 cases; any other code stops the script.
set -eu
R=${REDUCTIO:-target/release/reductio}
F=${FEASIBILITY_MAP:-target/release/examples/feasibility_map}
$F experiments/paper-table1.yaml paper/feasibility
$R report experiments/paper-table1.yaml --out paper \
  --variant experiments/paper-table1-physiological.yaml \
  --variant experiments/paper-table1-independent.yaml \
  --variant experiments/paper-table1-wrapped.yaml \
  --variant experiments/paper-table1-wrapped-physiological.yaml \
  --variant experiments/paper-table1-wrapped-identified.yaml \
  --variant experiments/paper-table1-wrapped-13.yaml \
  --variant experiments/paper-table1-wrapped-13-identified.yaml \
  --variant experiments/paper-table1-gait2392-arm.yaml \
  --variant experiments/paper-table1-gait2392-arm-identified.yaml \
  --variant experiments/paper-table1-gait2392.yaml
$R sobol experiments/studies/paper-table1-sensitivity.yaml --samples 512 --out paper/sensitivity
$R plan experiments/planning/case-*.yaml --out paper/planning >/dev/null || [ $? -eq 1 ]
