#!/usr/bin/env bash
# Runs the libFuzzer targets of an S2C_FUZZ build one after another, each for
# SECONDS on a scratch copy of its corpus and regressions (nothing is ever
# written into the repository), and prints per target the inputs executed,
# the rate and the crashes. Exits non-zero when any target crashed, leaked,
# timed out or ran out of memory; the reproducer is kept under
# BUILD/fuzz-findings/TARGET/ and its path printed.
#
#   tests/fuzz/run.sh BUILD SECONDS [TARGET...]   (default: every target)
#   FUZZ_SEED=N: libFuzzer's -seed (make fuzz-smoke fixes it, so a CI run
#   explores the same way each time; make fuzz leaves it random)
set -uo pipefail

build=${1:?usage: tests/fuzz/run.sh BUILD SECONDS [TARGET...]}
seconds=${2:?usage: tests/fuzz/run.sh BUILD SECONDS [TARGET...]}
shift 2
here=$(cd "$(dirname "$0")" && pwd)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(lcm console checkpoint config manifest store go2)

scratch=$(mktemp -d "${TMPDIR:-/tmp}/s2c-fuzz.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
build=$(cd "$build" && pwd) || exit 2
findings=$build/fuzz-findings
failed=0
summary=()
for t in "${targets[@]}"; do
  exe="$build/tests/fuzz/fuzz_$t"
  if [ ! -x "$exe" ]; then
    echo "fuzz: $exe is missing (build the S2C_FUZZ targets first: make fuzz-build)" >&2
    exit 2
  fi
  work="$scratch/$t"
  mkdir -p "$work/corpus" "$work/artifacts"
  for src in "$here/corpus/$t" "$here/regressions/$t"; do
    [ -d "$src" ] && cp -r "$src/." "$work/corpus/"
  done
  args=(-max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
        -artifact_prefix="$work/artifacts/")
  [ -f "$here/$t.dict" ] && args+=(-dict="$here/$t.dict")
  [ -n "${FUZZ_SEED:-}" ] && args+=(-seed="$FUZZ_SEED")
  (cd "$work" && "$exe" "${args[@]}" "$work/corpus" >"$work/log" 2>&1)
  rc=$?
  units=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/log" | tail -1)
  crashes=$(find "$work/artifacts" -type f | wc -l)
  if [ $rc -ne 0 ] || [ "$crashes" -ne 0 ]; then
    failed=1
    mkdir -p "$findings/$t"
    cp "$work/log" "$findings/$t/log"
    cp "$work"/artifacts/* "$findings/$t/" 2>/dev/null
    echo "fuzz: $t FAILED (exit $rc); log and reproducer(s) in $findings/$t/:" >&2
    grep -m3 -E "ERROR: |SUMMARY: |runtime error|fuzz_[a-z0-9]+: " "$work/log" | sed 's/^/  /' >&2
    find "$findings/$t" -type f ! -name log | sed 's/^/  reproducer: /' >&2
    [ "$crashes" -eq 0 ] && crashes=1
  fi
  summary+=("$(printf '%-11s %10s inputs %8s/s  %s crash(es)' "$t" "${units:-?}" "${rate:-?}" "$crashes")")
done
echo "fuzz: ${seconds} s per target"
printf '  %s\n' "${summary[@]}"
exit $failed
