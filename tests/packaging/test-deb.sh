#!/bin/sh
# Builds the Debian packages of this build folder (cpack, into a temporary
# folder: the build folder is left as it was), checks what they hold and runs
# lintian on them: any error or warning fails (tags carried on purpose are
# in packaging/lintian-overrides, with their reasons).
#
# Usage: test-deb.sh BUILD_DIR
set -eu
build=$(cd "$1" && pwd)
tmp=$(mktemp -d /tmp/s2c-deb-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "test-deb: $*" >&2; exit 1; }

command -v lintian >/dev/null || fail "lintian is not installed (scripts/install-deps.sh)"
cpack --config "$build/CPackConfig.cmake" -G DEB -B "$tmp" >"$tmp/cpack.log" 2>&1 \
  || { cat "$tmp/cpack.log"; fail "cpack failed"; }
debs=$(cd "$tmp" && ls *.deb | sort | tr '\n' ' ')
case "$debs" in
  "s2c-dev_"*"_"*".deb s2c_"*"_"*".deb ") ;;
  *) fail "expected s2c and s2c-dev packages, got: $debs" ;;
esac
run=$(ls "$tmp"/s2c_*.deb)
dev=$(ls "$tmp"/s2c-dev_*.deb)

dpkg-deb -c "$run" | awk '{print $6}' >"$tmp/run.txt"
dpkg-deb -c "$dev" | awk '{print $6}' >"$tmp/dev.txt"
for f in ./usr/bin/s2c ./usr/share/doc/s2c/copyright ./usr/share/doc/s2c/changelog.gz \
         ./etc/s2c/console.yaml ./usr/share/s2c/packaging/s2c-console.service; do
  grep -qx "$f" "$tmp/run.txt" || fail "s2c lacks $f"
done
for f in ./usr/share/doc/s2c-dev/copyright ./usr/share/doc/s2c-dev/changelog.gz \
         ./usr/include/s2c/backend/filter/learned.h ./usr/include/s2c/s2c_lcm/robot_cmd_t.hpp; do
  grep -qx "$f" "$tmp/dev.txt" || fail "s2c-dev lacks $f"
done
for pat in 'libs2c_filter\.a$' 'cmake/s2c/s2cConfig\.cmake$' 'pkgconfig/s2c\.pc$'; do
  grep -q "$pat" "$tmp/dev.txt" || fail "s2c-dev lacks $pat"
done
if grep -q '^\./usr/include\|\.a$' "$tmp/run.txt"; then fail "s2c holds development files"; fi
dpkg-deb -I "$run" conffiles | grep -qx /etc/s2c/console.yaml || fail "/etc/s2c/console.yaml is not a conffile"
# The copyright file is the machine-readable one, and the changelog's newest
# entry is the package's version.
dpkg-deb --fsys-tarfile "$run" | tar -xO ./usr/share/doc/s2c/copyright | head -1 \
  | grep -q '^Format: https://www.debian.org/doc/packaging-manuals/copyright-format/1.0/' \
  || fail "copyright is not in the DEP-5 format"
version=$(dpkg-deb -f "$run" Version)
dpkg-deb --fsys-tarfile "$run" | tar -xO ./usr/share/doc/s2c/changelog.gz | gzip -dc | head -1 \
  | grep -q "^s2c ($version) " || fail "the changelog's newest entry is not version $version"

# lintian: E: and W: fail; I: (informational) and overridden tags are shown only.
# Two tags follow from how this build folder was configured, not from the
# packaging, and are left out for such a build only (`make deb`, prefix /usr
# and S2C_NATIVE=OFF, gets the full check):
# - S2C_NATIVE=ON: s2c.pc passes -march=native on to its users (needed with
#   native libraries; cmake/install-library.cmake) -> pkg-config-bad-directive;
# - a prefix other than /usr: GNUInstallDirs' libdir is lib/, not the
#   multiarch lib/x86_64-linux-gnu/ -> pkg-config-unavailable-for-cross-compilation.
suppress=
cache=$build/CMakeCache.txt
if grep -q '^S2C_NATIVE:BOOL=ON$' "$cache"; then
  suppress=pkg-config-bad-directive
  echo "test-deb: native build (S2C_NATIVE=ON): not checking pkg-config-bad-directive (-march=native in s2c.pc)"
fi
if ! grep -q '^CMAKE_INSTALL_PREFIX:PATH=/usr$' "$cache"; then
  suppress=${suppress:+$suppress,}pkg-config-unavailable-for-cross-compilation
  echo "test-deb: prefix is not /usr: not checking pkg-config-unavailable-for-cross-compilation (lib/, not multiarch)"
fi
lintian --fail-on error,warning ${suppress:+--suppress-tags "$suppress"} "$run" "$dev" >"$tmp/lintian.txt" 2>&1 || {
  cat "$tmp/lintian.txt"
  fail "lintian found errors or warnings"
}
cat "$tmp/lintian.txt"
echo "test-deb: $(basename "$run") $(basename "$dev"): lintian clean (errors, warnings)"
