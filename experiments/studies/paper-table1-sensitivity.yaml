# Global sensitivity of the paper experiment's peak forces (Table 1 path, inverse dynamics):
# which parameter group explains the spread of the rod and muscle forces between patients.
# `reductio sobol experiments/studies/paper-table1-sensitivity.yaml --samples 512 --out paper/sensitivity`
# The spreads are those of paper-table1-population.yaml (assumptions, not measurements), but
# independent: Sobol indices split the variance between independent factors (a correlated group
# would be merged into one factor, and L_ts and L0 could not be told apart).
name: paper-table1-sensitivity
experiment: ../paper-table1.yaml
seed: 2008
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
