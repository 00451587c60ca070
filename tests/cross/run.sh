#!/usr/bin/env bash
# The robot's-CPU check (tests/cross/CMakeLists.txt registers it):
#   run.sh NATIVE CROSS WORKDIR ROBOT STATES
# NATIVE (this build's filter_check) makes random-weight networks at ROBOT's
# sizes and STATES recorded states of all three filter modes in WORKDIR/case,
# decides them (WORKDIR/x86_64.txt); CROSS (the aarch64 build) decides them
# under qemu-aarch64 (WORKDIR/aarch64.txt); NATIVE compares the two.
#   run.sh --self-test NATIVE WORKDIR
# The comparison itself: equal files pass; a file with one executed action
# moved by 0.05, one mode changed, or one projection no longer certified fails.
#
# Tolerances (filter_check compare):
#   modes: equal on every state.
#   network outputs (the policy's action, the executed action of pass and
#   fallback states: 1e-5 absolute, actions are in [-1, 1]; Q^, V and the
#   threshold tau: 1e-5 relative, |a - b| <= 1e-5 (1 + |a|)). The two builds
#   run the same source on the same inputs, but the float32 dot products
#   (widths up to 512) are summed in another order: Eigen's packets are 4
#   floats (NEON) on aarch64 and 8 (AVX2) or 16 (AVX-512) on x86 with
#   -march=native, and each build contracts multiply-adds into FMAs where its
#   vector code has them, rounding once where the other rounds twice. Measured
#   differences are below 1e-6 (a few float ulps); 1e-5 is ten times that and
#   still catches any real miscompilation or wrong kernel.
#   projected states: both executed actions certified (Q^(x, u) >= tau in
#   their own build) and within 2e-2 of each other. The Q-CBF search ends
#   with feasibility tests at points on the constraint Q^ = tau (that is what
#   it converges to), so a last-bit difference in Q^ can accept the
#   neighbouring iterate: most projections agree to 1e-5, a few percent end
#   one refinement step apart with iteration counts that differ by one
#   (10 000 states per robot: 99 % within 5e-4, the largest 3.9e-3 planar and
#   7.1e-3 go2; 2e-2 leaves room for that tail). Both are certified; which boundary
#   point a CPU lands on is not a property of the arithmetic.
# Modes can be compared exactly because filter_check make keeps only states
# whose mode survives a 1e-6 relative perturbation of the observation.
# S2C_CROSS_ACTION_TOL, S2C_CROSS_VALUE_TOL and S2C_CROSS_PROJECTION_TOL
# override them (e.g. 0, to watch the test fail on the last-bit differences).
set -euo pipefail

ACTION_TOL=${S2C_CROSS_ACTION_TOL:-1e-5}
VALUE_TOL=${S2C_CROSS_VALUE_TOL:-1e-5}
PROJECTION_TOL=${S2C_CROSS_PROJECTION_TOL:-2e-2}
QEMU=${S2C_QEMU_AARCH64:-qemu-aarch64}
SYSROOT=/usr/aarch64-linux-gnu

if [ "${1:-}" = --self-test ]; then
  [ $# -eq 3 ] || { echo "usage: run.sh --self-test NATIVE WORKDIR" >&2; exit 2; }
  native=$2 work=$3
  rm -rf "$work" && mkdir -p "$work"
  "$native" make "$work/case" --robot planar --states 60 --seed 11 >/dev/null
  "$native" run "$work/case" "$work/a.txt" >/dev/null
  "$native" compare "$work/a.txt" "$work/a.txt" || { echo "FAIL: a file differs from itself" >&2; exit 1; }
  # Line 5 is state 3: move its last executed action by 0.05.
  awk 'NR == 5 { $NF = $NF + 0.05 } { print }' "$work/a.txt" > "$work/moved.txt"
  # State 7 (line 9): another mode.
  awk 'NR == 9 { $2 = ($2 == "pass" ? "fallback" : "pass") } { print }' "$work/a.txt" > "$work/mode.txt"
  # The first projected state: Q^ at its executed action below tau.
  awk '$2 == "projected" && !done { $7 = $6 - 1; done = 1 } { print }' "$work/a.txt" > "$work/uncertified.txt"
  for bad in moved mode uncertified; do
    set +e
    out=$("$native" compare "$work/a.txt" "$work/$bad.txt")
    rc=$?
    set -e
    echo "$out"
    if [ $rc -ne 1 ] || ! grep -q "FAIL: 1 of 60 states disagree" <<<"$out"; then
      echo "FAIL: compare accepted $work/$bad.txt (exit $rc)" >&2
      exit 1
    fi
  done
  grep -q "state 3 differs:.*executed\[2\]" <<<"$("$native" compare "$work/a.txt" "$work/moved.txt" || true)" \
    || { echo "FAIL: the moved action is not named" >&2; exit 1; }
  grep -q "not certified in B" <<<"$("$native" compare "$work/a.txt" "$work/uncertified.txt" || true)" \
    || { echo "FAIL: the uncertified projection is not named" >&2; exit 1; }
  echo "self-test: compare passes equal decisions and fails a moved action, a changed mode and an uncertified projection"
  exit 0
fi

[ $# -eq 5 ] || { echo "usage: run.sh NATIVE CROSS WORKDIR ROBOT STATES" >&2; exit 2; }
native=$1 cross=$2 work=$3 robot=$4 states=$5
kind=$(file -b "$cross")
case "$kind" in
  *"ARM aarch64"*) ;;
  *) echo "FAIL: $cross is not an aarch64 program: $kind" >&2; exit 1 ;;
esac
rm -rf "$work" && mkdir -p "$work"
"$native" make "$work/case" --robot "$robot" --states "$states" --seed 7
"$native" run "$work/case" "$work/x86_64.txt"
start=$(date +%s.%N)
"$QEMU" -L "$SYSROOT" "$cross" run "$work/case" "$work/aarch64.txt"
end=$(date +%s.%N)
echo "qemu-aarch64: $states states in $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.2f", b - a }') s" \
     "(a functional check: emulated time says nothing about the robot's CPU)"
"$native" compare "$work/x86_64.txt" "$work/aarch64.txt" --action-tol "$ACTION_TOL" --value-tol "$VALUE_TOL" \
  --projection-tol "$PROJECTION_TOL"
