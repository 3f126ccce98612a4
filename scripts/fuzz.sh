#!/usr/bin/env bash
# Runs every fuzz target for a bounded time from its seeds; fails on any finding (crash,
# sanitizer report, leak, out-of-memory, per-input timeout). Findings go to OUT/artifacts.
# Usage: scripts/fuzz.sh FUZZ_BIN_DIR SEED_DIR OUT_DIR [seconds per target, default 60]
#   [targets...]   (default: decode headers mask tarp gltf_expand)
# HFDRACO_FUZZ_JOBS (default: number of cores, at most 2) targets run side by side.
set -uo pipefail
bin="$(cd "$1" && pwd)"
seeds="$2"
out="$3"
seconds="${4:-60}"
shift 4 2>/dev/null || shift $#
targets=("$@")
((${#targets[@]})) || targets=(decode headers mask tarp gltf_expand)
jobs="${HFDRACO_FUZZ_JOBS:-$(nproc)}"
((jobs > 2)) && jobs=2
mkdir -p "$out/artifacts"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

run_target() {
  local t="$1"
  mkdir -p "$out/corpus/$t"
  # -timeout: one input may take at most 30 s (the caps make the slowest legal 4 KB input a
  # few seconds under the sanitizers); -rss_limit_mb: the caps keep a 4 KB input far below.
  "$bin/fuzz_$t" "$out/corpus/$t" "$seeds/$t" -max_total_time="$seconds" -timeout=30 \
      -rss_limit_mb=2048 -max_len=4096 -print_final_stats=1 \
      -artifact_prefix="$out/artifacts/$t-" >"$out/$t.log" 2>&1
  local rc=$?
  local runs cov
  runs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$out/$t.log" | grep -o '[0-9]*$')
  cov=$(grep -o 'cov: [0-9]*' "$out/$t.log" | tail -1 | grep -o '[0-9]*$')
  echo "fuzz: $t: exit $rc, ${runs:-?} executions in ${seconds} s, coverage ${cov:-?} edges," \
       "corpus $(ls "$out/corpus/$t" | wc -l) inputs"
  return "$rc"
}

failed=0
pids=()
names=()
for t in "${targets[@]}"; do
  [ -x "$bin/fuzz_$t" ] || { echo "fuzz: missing $bin/fuzz_$t"; failed=1; continue; }
  run_target "$t" &
  pids+=($!)
  names+=("$t")
  if ((${#pids[@]} >= jobs)); then
    wait "${pids[0]}" || failed=1
    pids=("${pids[@]:1}")
  fi
done
for p in "${pids[@]}"; do wait "$p" || failed=1; done

if compgen -G "$out/artifacts/*" >/dev/null; then
  failed=1
  echo "fuzz: FINDINGS (reproduce with FUZZ_BIN/fuzz_<target> <file>):"
  ls -l "$out/artifacts"
  for t in "${names[@]}"; do
    if grep -qE "ERROR|finding|SUMMARY" "$out/$t.log"; then
      echo "---- $t"; grep -E -A25 "ERROR|hfdraco fuzz finding" "$out/$t.log" | head -60
    fi
  done
fi
exit "$failed"
