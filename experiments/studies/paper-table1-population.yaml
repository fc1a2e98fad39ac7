# A virtual population on the paper experiment (Table 1 path, inverse dynamics): how much the rod
# and muscle forces spread between patients, and how likely the path is to cross a force limit.
# `reductio montecarlo experiments/studies/paper-table1-population.yaml --samples 10000 --out out/population`
# Spreads are assumptions, not measurements: rest lengths scale with the patient's segment
# lengths (L0 and L_ts correlated), muscle strength varies more, and the fragment is fixed to the
# platform within a few millimetres of the planned position.
name: paper-table1-population
experiment: ../paper-table1.yaml
seed: 2015
parameters:
  - {name: lts, parameter: tendon_slack_length, draw: per-muscle,
     factor: {normal: {mean: 1.0, sd: 0.02, min: 0.94, max: 1.06}}}
  - {name: l0, parameter: optimal_fibre_length, draw: per-muscle,
     factor: {normal: {mean: 1.0, sd: 0.05, min: 0.85, max: 1.15}}}
  - {name: f0, parameter: max_isometric_force, draw: per-muscle,
     factor: {log-normal: {median: 1.0, sigma: 0.2}}}
  - {name: fixation-y, parameter: fixation_y, offset: {uniform: {min: -5, max: 5}}}
  - {name: fixation-z, parameter: fixation_z, offset: {uniform: {min: -5, max: 5}}}
  - {name: mass, parameter: body_mass, offset: {normal: {mean: 0, sd: 0.5, min: -1.5, max: 1.5}}}
correlations:
  - {parameters: [lts, l0], matrix: [[1, 0.5], [0.5, 1]]}
limits:
  - leg-force: {name: "a rod force above 300 N", max_n: 300}
  - muscle-force: {name: "a muscle force above 300 N", max_n: 300}
