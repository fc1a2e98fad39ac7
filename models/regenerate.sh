#!/usr/bin/env sh
# Regenerate the shipped models (run from the repository root, with ../shared/ beside it):
# the three imported gait2392 models, the first attempt's calibrated one, the straight-line
# Rajagopal model, then the calibrated models and robots of the reproduction variants and of the
# model comparison. The committed files are these commands' output byte for byte (.ci/run checks
# that git stays clean).
# calibration.json of each fit goes to $CALIBRATION_OUT/<experiment> (default out/calibration).
set -eu
O=${GAIT2392_OSIM:-../shared/data/gait2392/gait2392_thelen2003muscle.osim}
RAJ=${RAJAGOPAL_DATA:-../shared/data/rajagopal2016}
R=${REDUCTIO:-target/release/reductio}
C=${CALIBRATION_OUT:-out/calibration}
$R import-osim "$O" --fracture-y-mm -250 \
  --muscles bifemlh_r,bifemsh_r,semiten_r,semimem_r,grac_r,sar_r,rect_fem_r,tfl_r \
  --name femur-lower-middle-8 --out models/femur-lower-middle-8.yaml
$R import-osim "$O" --fracture-y-mm -250 \
  --muscles bifemlh_r,bifemsh_r,semiten_r,semimem_r,grac_r,sar_r,rect_fem_r,add_mag3_r \
  --name femur-lower-middle-8b --out models/femur-lower-middle-8b.yaml
$R import-osim "$O" --fracture-y-mm -250 --name femur-lower-middle-12 \
  --out models/femur-lower-middle-12.yaml
$R calibrate experiments/paper-table1-gait2392.yaml --out "$C/paper-table1-gait2392"
python3 models/tools/rajagopal_straight.py "$RAJ" > models/femur-lower-middle-rajagopal-straight.yaml
$R calibrate experiments/paper-table1.yaml --out "$C/paper-table1"
$R calibrate experiments/paper-table1-physiological.yaml --out "$C/paper-table1-physiological"
# The model comparison (paper/README.md, "Variants side by side"): gait2392 and the wrapped
# Rajagopal models (imported from Rajagopal2016.osim, see models/README.md) on the support-arm robot.
$R calibrate experiments/paper-table1-gait2392-arm-identified.yaml --out "$C/paper-table1-gait2392-arm-identified"
$R calibrate experiments/paper-table1-wrapped-physiological.yaml --out "$C/paper-table1-wrapped-physiological"
$R calibrate experiments/paper-table1-wrapped-identified.yaml --out "$C/paper-table1-wrapped-identified"
$R calibrate experiments/paper-table1-wrapped-13-identified.yaml --out "$C/paper-table1-wrapped-13-identified"
