#!/usr/bin/env bash
# `maif report` on a Slurm cluster: one job array of N shards, then a merge job that runs only when every
# shard succeeded (afterok). The shards write DIR/shard-K (K = SLURM_ARRAY_TASK_ID), the merge writes
# the report into DIR/report, byte for byte the report one unsharded run would write.
#
#   app/slurm/maif_report_slurm.sh --maif PATH/TO/maif --out DIR --shards N [sbatch options --] [report options]
#     e.g. app/slurm/maif_report_slurm.sh --maif build/app/maif --out /scratch/report --shards 40 \
#            --partition cpu --cpus 2 -- --goals 1000
#   Prints the array's and the merge's job ids. Each shard runs `maif report --jobs CPUS` on its node;
#   a shard that is requeued or rerun continues with --resume (finished episodes are kept).
#   DIR must be on a file system every node sees.
#
# Internal modes (run by the jobs themselves): shard, merge.
set -euo pipefail

mode=submit
if [ "${1:-}" = shard ] || [ "${1:-}" = merge ]; then mode=$1; shift; fi

maif="" out="" shards="" cpus=1 partition="" time_limit=""
while [ $# -gt 0 ]; do
  case "$1" in
    --maif) maif=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --shards) shards=$2; shift 2 ;;
    --cpus) cpus=$2; shift 2 ;;
    --partition) partition=$2; shift 2 ;;
    --time) time_limit=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "maif_report_slurm.sh: unknown option '$1' (report options go after --)" >&2; exit 2 ;;
  esac
done
report_options=("$@")

fail() { echo "maif_report_slurm.sh: $*" >&2; exit 2; }
[ -n "$maif" ] && [ -x "$maif" ] || fail "--maif: not an executable: '${maif}'"
[ -n "$out" ] || fail "--out DIR is required"
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || fail "--shards: expected a positive integer, got '${shards}'"
[[ "$cpus" =~ ^[1-9][0-9]*$ ]] || fail "--cpus: expected a positive integer, got '${cpus}'"
maif=$(cd "$(dirname "$maif")" && pwd)/$(basename "$maif")
mkdir -p "$out"
out=$(cd "$out" && pwd)

case "$mode" in
  submit)
    self=$(cd "$(dirname "$0")" && pwd)/$(basename "$0")
    common=(--parsable --chdir "$out" --cpus-per-task "$cpus")
    [ -n "$partition" ] && common+=(--partition "$partition")
    [ -n "$time_limit" ] && common+=(--time "$time_limit")
    pass=(--maif "$maif" --out "$out" --shards "$shards" --cpus "$cpus" -- "${report_options[@]}")
    array=$(sbatch "${common[@]}" --job-name maif-report --array "0-$((shards - 1))" \
              --output "$out/slurm-shard-%a.log" "$self" shard "${pass[@]}")
    array=${array%%;*}
    merge=$(sbatch "${common[@]}" --job-name maif-report-merge --dependency "afterok:$array" \
              --output "$out/slurm-merge.log" "$self" merge "${pass[@]}")
    merge=${merge%%;*}
    echo "array $array merge $merge"
    ;;
  shard)
    k=${SLURM_ARRAY_TASK_ID:?shard mode runs inside a Slurm array job}
    dir="$out/shard-$k"
    resume=()
    [ -f "$dir/manifest.json" ] && resume=(--resume)
    exec "$maif" report --out "$dir" --shard "$k/$shards" --jobs "$cpus" --no-progress "${resume[@]}" \
      "${report_options[@]}"
    ;;
  merge)
    dirs=()
    for ((k = 0; k < shards; ++k)); do dirs+=("$out/shard-$k"); done
    exec "$maif" report merge --out "$out/report" "${dirs[@]}"
    ;;
esac
