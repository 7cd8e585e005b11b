#!/usr/bin/env bash
# A robustness sweep across a Slurm cluster: an array of N jobs, each running one shard of the
# sweep (`pilc sweep SPEC --out DIR/shards/K --shard K/N`, on the cores Slurm gives it), then a
# merge job that joins the shards into DIR (results.csv, sweep.json, runs/, index.html with its
# figures): the same table, row for row and bit for bit, as one `pilc sweep SPEC --out DIR`.
#
# Submit from the folder that SPEC and DIR are relative to (jobs start there), N = 8 here:
#
#   array=$(sbatch --parsable --array=0-7 examples/sweep.slurm examples/robustness.toml out/robustness)
#   sbatch --dependency=afterok:$array examples/sweep.slurm --merge out/robustness
#
# The merge job starts once every shard has finished without error (afterok on the array job
# waits for all of its tasks); if one fails it never starts (squeue shows it pending with
# DependencyNeverSatisfied): fix the cause, `scancel` it, submit the failed tasks again with
# the sweep's shard count in $SHARDS (`SHARDS=8 sbatch --array=3,5 examples/sweep.slurm ...`:
# the count of that array is 2) and then the merge job. A shard whose folder exists goes on
# with `--resume`, skipping the runs it finished.
#
# pilc is taken from $PILC (default: `pilc` on the PATH; sbatch passes the environment on), and
# it finds its FMU beside itself (or pass --fmu through $PILC_ARGS). Each shard uses the CPUs
# its task is given (--cpus-per-task below or on the sbatch line). Logs: slurm-<job>_<task>.out
# in the submitting folder (--output to change).
#SBATCH --job-name=pilc-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail

PILC="${PILC:-pilc}"
# Split on purpose: extra arguments for every pilc sweep call, e.g. "--fmu path/to/Stage.fmu".
read -r -a extra <<<"${PILC_ARGS:-}"

if [[ "${1:-}" == "--merge" ]]; then
    dir="${2:?usage: sbatch --dependency=afterok:JOB sweep.slurm --merge DIR}"
    shopt -s nullglob
    shards=("$dir"/shards/*/)
    if ((${#shards[@]} == 0)); then
        echo "sweep.slurm: no shard folders in $dir/shards" >&2
        exit 1
    fi
    # merge checks that every shard of the sweep is there, once, and complete.
    exec "$PILC" sweep merge --out "$dir" "${shards[@]%/}"
fi

spec="${1:?usage: sbatch --array=0-(N-1) sweep.slurm SPEC DIR}"
dir="${2:?usage: sbatch --array=0-(N-1) sweep.slurm SPEC DIR}"
if [[ -z "${SLURM_ARRAY_TASK_ID:-}" || -z "${SLURM_ARRAY_TASK_COUNT:-}" ]]; then
    echo "sweep.slurm: submit it as an array job: sbatch --array=0-(N-1) $0 SPEC DIR" >&2
    exit 2
fi
# With --array=0-(N-1) the task ids are 0..N-1 and the count N: the shard K/N.
k="$SLURM_ARRAY_TASK_ID"
n="${SHARDS:-$SLURM_ARRAY_TASK_COUNT}"
out="$dir/shards/$k"
mkdir -p "$dir/shards"
resume=()
[[ -e "$out" ]] && resume=(--resume)
exec "$PILC" sweep "$spec" --out "$out" --shard "$k/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" \
    --quiet "${resume[@]}" "${extra[@]}"
