#!/bin/sh
# ctest lcm_spy_wrapper: the wrapper starts lcm-spy on a virtual display with
# every s2c type found, and lcm-spy is still up (its window open) after a few
# seconds; Debian's own launcher stops at -Xincgc.
#   check-s2c-lcm-spy.sh WRAPPER NTYPES
# It reads an empty log (Java LCM reports the log's end as an EOFException).
set -u
wrapper=$1 ntypes=$2
out=$(mktemp) log=$(mktemp)
trap 'rm -f "$out" "$log"' EXIT
# Inside xvfb-run, so that it takes its X server down itself when we are done.
xvfb-run -a sh -c '
  "$1" --lcm-url="file://$2?mode=r" >"$3" 2>&1 &
  pid=$!
  sleep 4
  if kill -0 $pid 2>/dev/null; then echo ALIVE >>"$3"; kill $pid; fi
  wait $pid 2>/dev/null
  exit 0' sh "$wrapper" "$log" "$out"
cat "$out"
grep -q "^Found $ntypes LCM types" "$out" || { echo "FAIL: lcm-spy did not find the $ntypes s2c types"; exit 1; }
grep -q "^ALIVE" "$out" || { echo "FAIL: lcm-spy did not stay up"; exit 1; }
if grep -q "Unrecognized option\|ClassNotFound\|NoClassDefFound\|UnsupportedClassVersion\|HeadlessException\|Error:" "$out"; then echo "FAIL: lcm-spy reported an error"; exit 1; fi
if command -v lcm-spy >/dev/null && ! lcm-spy --help 2>&1 | grep -q "Unrecognized option: -Xincgc"; then
  echo "NOTE: Debian's lcm-spy starts now; docs/HARDWARE.md says it does not"
fi
echo "PASS: s2c-lcm-spy starts lcm-spy with $ntypes s2c types"
