#!/usr/bin/env bash
# The merge after a sweep's array job (submitted by slurm/submit.sh with
# --dependency=afterok:ARRAY_JOB): joins OUT_DIR/shard-1 … OUT_DIR/shard-N into
# OUT_DIR/merged. `furuta sweep merge` refuses missing, overlapping or mismatched shards.
#
#   sbatch --dependency=afterok:JOBID slurm/merge.sbatch OUT_DIR N
#SBATCH --job-name=furuta-sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=furuta-sweep-merge-%j.out
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: sbatch $0 OUT_DIR N" >&2
  exit 2
fi
out=$1
n=$2
dirs=()
for ((k = 1; k <= n; k++)); do
  dirs+=("$out/shard-$k")
done
exec "${FURUTA:-furuta}" sweep merge "${dirs[@]}" --out "$out/merged"
