#!/usr/bin/env bash
# Writes one man page per command of the s2c at $1 into $2 (gzipped, as a
# Debian package ships them): s2c.1.gz for s2c itself and s2c-PATH.1.gz for
# each command path `s2c completion commands` lists (s2c-config-show.1.gz
# for `s2c config show`). Each page is help2man's rendering of that command's
# --help, so the pages follow the options; $3 is the version they carry.
#   packaging/man/generate.sh S2C OUTDIR VERSION
set -euo pipefail
s2c=$1 out=$2 version=$3
command -v help2man >/dev/null || { echo "man pages: help2man is missing (scripts/install-deps.sh installs it)" >&2; exit 1; }
mkdir -p "$out"
rm -f "$out"/*.1.gz
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

page() {  # page NAME DESCRIPTION [COMMAND WORDS...]
  local name=$1 desc=$2
  shift 2
  # help2man names the page after the program it runs: a wrapper per command.
  printf '#!/bin/sh\nexec "%s" %s "$@"\n' "$s2c" "$*" > "$work/$name"
  chmod +x "$work/$name"
  help2man --no-info --no-discard-stderr --section=1 --source="s2c $version" \
    --version-string="$version" --name="$desc" --output="$work/$name.1" "$work/$name"
  gzip -9n -c "$work/$name.1" > "$out/$name.1.gz"
}

page s2c "Safety to Competence: safe, competitive robot policies"
n=1
while IFS=$'\t' read -r path desc; do
  [ -n "$path" ] || continue
  page "s2c-${path// /-}" "$desc" "$path"
  n=$((n + 1))
done < <("$s2c" completion commands)
echo "man pages: $n written to $out"
