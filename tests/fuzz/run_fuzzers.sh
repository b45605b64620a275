#!/usr/bin/env bash
# bash tests/fuzz/run_fuzzers.sh SECONDS FUZZ_BIN_DIR [TARGET...]
# Runs each libFuzzer target for SECONDS on a scratch copy of its committed seed corpus
# (tests/fuzz/corpus/<target>; new inputs go to FUZZ_BIN_DIR/work/<target>, the committed corpus is
# only read), two at a time (the machine has two cores). Prints one line per target with its
# executions; exits non-zero if any target reports a crash, a leak, a timeout or a sanitizer error,
# after printing the end of its log (the reproducer is FUZZ_BIN_DIR/work/crash-<target>-*).
set -uo pipefail
seconds=$1 bin=$2
shift 2
top=$(cd "$(dirname "$0")/../.." && pwd)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(safetensors npy dataset urdf cli golden)
work="$bin/work"
mkdir -p "$work"
export LSAN_OPTIONS="suppressions=$top/tests/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
run_one() {  # run_one TARGET
  local t=$1
  rm -rf "$work/$t"
  mkdir -p "$work/$t"
  local start=$SECONDS seeds="$top/tests/fuzz/corpus/$t"
  # The golden-trace reader's seeds: 24-step traces of each controller (maif-golden record --steps 24;
  # checked by ctest golden_fuzz_seeds_check), small enough for thousands of replays a second.
  [ "$t" = golden ] && seeds="$top/tests/fuzz/golden_seeds"
  "$bin/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/crash-$t-" "$work/$t" "$seeds" >"$work/$t.log" 2>&1
  local rc=$?
  echo $((SECONDS - start)) >"$work/$t.seconds"
  return $rc
}
pids=() names=()
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=($!) names+=("$t")
  if [ ${#pids[@]} -eq 2 ]; then wait "${pids[0]}"; echo $? >"$work/${names[0]}.rc"; pids=("${pids[1]}"); names=("${names[1]}"); fi
done
for i in "${!pids[@]}"; do wait "${pids[$i]}"; echo $? >"$work/${names[$i]}.rc"; done
failed=0
for t in "${targets[@]}"; do
  rc=$(cat "$work/$t.rc")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$t.log" | tail -1)
  echo "fuzz_$t: $(cat "$work/$t.seconds") s, ${execs:-?} executions, exit $rc"
  if [ "$rc" != 0 ]; then
    failed=1
    tail -n 40 "$work/$t.log"
  fi
done
exit $failed
