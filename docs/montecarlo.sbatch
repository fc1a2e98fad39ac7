#!/bin/bash
# A Monte Carlo study as a Slurm job array: one shard per array task, then one merge.
#
#   sbatch --array=0-15 docs/montecarlo.sbatch                 # 16 shards of the study
#   sbatch --dependency=afterok:<array job id> --wrap \
#     "reductio merge out/population/shard-* --out out/population/merged"
#
# or, in one go, `sbatch --wait --array=0-15 docs/montecarlo.sbatch && reductio merge ...`.
# Every shard draws its own deterministic slice of the samples (sample i always uses stream i
# of the study's seed), so the merge is bit for bit the unsharded result, whatever the number
# of shards or the nodes they ran on. `.ci/slurm-test` runs this on a single-node Slurm.
#SBATCH --job-name=reductio-montecarlo
#SBATCH --cpus-per-task=4
#SBATCH --time=00:30:00
#SBATCH --output=out/population/slurm-%A_%a.log
set -euo pipefail
STUDY=${STUDY:-experiments/studies/paper-table1-population.yaml}
SAMPLES=${SAMPLES:-10000}
OUT=${OUT:-out/population}
REDUCTIO=${REDUCTIO:-target/release/reductio}
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
exec "$REDUCTIO" montecarlo "$STUDY" --samples "$SAMPLES" \
  --shard "${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}" \
  --out "$OUT/shard-${SLURM_ARRAY_TASK_ID}"
