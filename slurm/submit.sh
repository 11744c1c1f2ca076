#!/usr/bin/env bash
# Submits a sweep to Slurm: an array of N shards (slurm/sweep.sbatch) and a merge job that
# runs once every shard succeeded (slurm/merge.sbatch, --dependency=afterok).
#
#   slurm/submit.sh SWEEP_FILE OUT_DIR N [sbatch options…]
#
# e.g. `FURUTA=$PWD/target/release/furuta slurm/submit.sh experiments/sweeps/observer-study.toml
# /scratch/$USER/study 64 --partition=short --time=00:30:00`. Options after N go to both
# jobs. FURUTA (default: `furuta` on PATH) must be reachable from the compute nodes, and so
# must SWEEP_FILE and OUT_DIR (a shared file system); they are made absolute here. Prints
# the two job ids; results in OUT_DIR/merged/cells.csv.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 SWEEP_FILE OUT_DIR N [sbatch options…]" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
file=$(realpath "$1")
out=$(realpath -m "$2")
n=$3
shift 3
case $n in
  '' | *[!0-9]* | 0) echo "N must be a positive integer, got '$n'" >&2; exit 2 ;;
esac
furuta=${FURUTA:-$(command -v furuta || true)}
if [ -z "$furuta" ] || [ ! -x "$furuta" ]; then
  echo "set FURUTA to the furuta binary (cargo build --release -p experiments --features cli --bin furuta)" >&2
  exit 2
fi
export FURUTA=$(realpath "$furuta")
# Fail before submitting if the sweep file is invalid.
"$FURUTA" sweep plan "$file" >/dev/null
mkdir -p "$out"
array=$(sbatch --parsable --array="1-$n" --chdir="$out" "$@" "$here/sweep.sbatch" "$file" "$out")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --chdir="$out" "$@" "$here/merge.sbatch" "$out" "$n")
merge=${merge%%;*}
echo "array job $array ($n shards), merge job $merge; results in $out/merged"
