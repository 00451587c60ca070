#!/bin/sh
# The shipped console configuration (packaging/console.yaml, installed as
# /etc/s2c/console.yaml) is accepted by `s2c console`, started with the
# systemd unit's own command line (packaging/s2c-console.service) with only
# the paths and the LCM URL moved into a temporary folder: hardware mode (no
# twin), HMAC key through the unit's credential path. The unit file itself
# passes `systemd-analyze verify` where that is available.
#
# Usage: test-console-config.sh S2C_EXE SOURCE_DIR
set -eu
exe=$(cd "$(dirname "$1")" && pwd)/$(basename "$1") src=$2
yaml=$src/packaging/console.yaml
unit=$src/packaging/s2c-console.service
tmp=$(mktemp -d /tmp/s2c-console-config.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "test-console-config: $*" >&2; exit 1; }

# The loader reads every key of the file (an unknown key or a bad value is
# exit 2) and the values are the file's.
"$exe" config show --config "$yaml" --sections console game filter >"$tmp/show.yaml" \
  || fail "s2c config show refused $yaml"
for want in "key_file: /etc/s2c/console.key" "variant: asymmetric" "kind: qcbf" "robot: go2"; do
  grep -Eq "^ *$want( +#|$)" "$tmp/show.yaml" || fail "resolved configuration lacks '$want'"
done

# The unit's ExecStart, with its paths and URL moved here (no udpm:// outside
# a network namespace) and a 1 s duration.
exec_line=$(sed -n 's/^ExecStart=//p' "$unit")
case "$exec_line" in
  "/usr/bin/s2c console --config /etc/s2c/console.yaml "*) ;;
  *) fail "the unit does not start s2c console with /etc/s2c/console.yaml: $exec_line" ;;
esac
mkdir "$tmp/credentials"
head -c 32 /dev/urandom >"$tmp/credentials/console.key"
args=$(printf '%s\n' "$exec_line" | sed -e "s#^/usr/bin/s2c ##" -e "s#/etc/s2c/console.yaml#$yaml#" \
  -e "s#%d/#$tmp/credentials/#" -e 's#"udpm://[^"]*"#memq://#' -e "s#/var/lib/s2c/#$tmp/#")
case "$args" in *%*|*/etc/*|*/var/lib/*|*udpm*) fail "unexpected parts left in the unit's command: $args" ;; esac
# shellcheck disable=SC2086
(cd "$tmp" && "$exe" $args --duration 1) >"$tmp/console.txt" 2>&1 || {
  cat "$tmp/console.txt"
  fail "s2c console refused the shipped configuration ($args)"
}
grep -q "robot go2, asymmetric game, 50 Hz, watchdog 100 ms, HMAC required" "$tmp/console.txt" \
  || { cat "$tmp/console.txt"; fail "the console did not run with the shipped settings"; }
[ -f "$tmp/trials.db" ] || fail "no trial store at the unit's --store path"
echo "test-console-config: $(head -2 "$tmp/console.txt" | tail -1 | sed 's/^ *//')"

if command -v systemd-analyze >/dev/null; then
  sed "s#/usr/bin/s2c#$exe#" "$unit" >"$tmp/s2c-console.service"
  # Unknown keys are only printed (exit 0): any output fails.
  systemd-analyze verify "$tmp/s2c-console.service" >"$tmp/verify.txt" 2>&1 && [ ! -s "$tmp/verify.txt" ] \
    || { cat "$tmp/verify.txt"; fail "systemd-analyze verify refused the unit"; }
  echo "test-console-config: systemd-analyze verify: unit accepted"
fi
