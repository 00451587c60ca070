#!/bin/sh
# The installed library, as another project sees it: installs the `dev`
# component into a temporary prefix, checks the layout, builds
# examples/embed_filter against it twice (find_package(s2c) and pkg-config)
# and runs both on a filter folder made by make_test_filter, whose expected
# output is what the in-tree library computes for the same input.
#
# Usage: test-install.sh BUILD_DIR SOURCE_DIR MAKE_TEST_FILTER CXX
set -eu
build=$1 src=$2 make_filter=$3 cxx=$4
tmp=$(mktemp -d /tmp/s2c-install-test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
fail() { echo "test-install: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" --component dev >"$tmp/install.log" \
  || { cat "$tmp/install.log"; fail "cmake --install failed"; }
for f in include/s2c/backend/filter/learned.h include/s2c/backend/filter/networks.h \
         include/s2c/backend/nn/mlp.h include/s2c/backend/base/config.h \
         include/s2c/backend/comm/messages.h include/s2c/s2c_lcm/robot_cmd_t.hpp; do
  [ -f "$prefix/$f" ] || fail "missing $f"
done
# Every header of the exported folders, including ones added since configuring.
for d in base game nn filter policy comm; do
  for h in "$src"/backend/$d/*.h; do
    [ -f "$prefix/include/s2c/backend/$d/$(basename "$h")" ] || fail "backend/$d/$(basename "$h") not installed"
  done
done
for l in base game nn filter policy comm; do
  [ -n "$(find "$prefix" -name "libs2c_$l.a")" ] || fail "libs2c_$l.a not installed"
done
config=$(find "$prefix" -name s2cConfig.cmake)
pc=$(find "$prefix" -name s2c.pc)
[ -n "$config" ] && [ -n "$pc" ] || fail "no s2cConfig.cmake or s2c.pc under $prefix"
# Relocatable: nothing installed points back into the source or build tree.
if grep -rlF -e "$src/" -e "$(cd "$build" && pwd)/" "$prefix/lib" "$prefix/share" 2>/dev/null | grep -q .; then
  fail "installed files name the source or build tree: $(grep -rlF -e "$src/" "$prefix/lib" | head -3)"
fi
echo "test-install: $(find "$prefix" -type f | wc -l) files in the dev component"

# The deploy folder the example reads.
"$make_filter" "$tmp/deploy"
grep -q '^mode projected ' "$tmp/deploy/expected.txt" || fail "the test input is not a projection"

launcher=
command -v ccache >/dev/null && launcher=-DCMAKE_CXX_COMPILER_LAUNCHER=ccache
# find_package(s2c), warnings as errors (the installed headers must be clean
# for a consumer's own flags).
cmake -S "$src/examples/embed_filter" -B "$tmp/example" -DCMAKE_PREFIX_PATH="$prefix" \
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" $launcher \
      "-DCMAKE_CXX_FLAGS=-Wall -Wextra -Werror" >"$tmp/configure.log" \
  || { cat "$tmp/configure.log"; fail "configuring examples/embed_filter failed"; }
cmake --build "$tmp/example" >"$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; fail "building examples/embed_filter failed"; }
"$tmp/example/embed_filter" "$tmp/deploy" planar <"$tmp/deploy/input.txt" >"$tmp/out.txt"
diff -u "$tmp/deploy/expected.txt" "$tmp/out.txt" || fail "embed_filter (CMake package) differs from the in-tree filter"
echo "test-install: find_package(s2c) build: $(sed -n 2p "$tmp/out.txt")"

# A filter for another robot is refused with the field named (exit 2).
set +e
"$tmp/example/embed_filter" "$tmp/deploy" go2 <"$tmp/deploy/input.txt" >/dev/null 2>"$tmp/err.txt"
rc=$?
set -e
[ $rc -eq 2 ] || fail "a filter for another robot: exit $rc, expected 2"
grep -q "filter robot = 'planar'" "$tmp/err.txt" || fail "a filter for another robot: $(cat "$tmp/err.txt")"

# pkg-config: the same program from one compiler line. s2c's own include
# root stays -I, so -Werror checks the installed headers; the dependencies'
# (Eigen warns under -march=native) become -isystem, as CMake makes them.
flags=$(PKG_CONFIG_PATH=$(dirname "$pc") pkg-config --cflags --libs s2c) || fail "pkg-config s2c failed"
case "$flags" in *"-I$prefix/"*"/include/s2c "*) ;; *) fail "pkg-config's flags lack the include root: $flags" ;; esac
flags=$(printf '%s\n' "$flags" | sed 's# -I/usr/# -isystem /usr/#g')
$cxx -std=c++20 -O2 -Wall -Wextra -Werror "$src/examples/embed_filter/main.cpp" $flags -o "$tmp/embed_pc" \
  || fail "building with pkg-config's flags failed: $flags"
"$tmp/embed_pc" "$tmp/deploy" <"$tmp/deploy/input.txt" >"$tmp/out_pc.txt"
diff -u "$tmp/deploy/expected.txt" "$tmp/out_pc.txt" || fail "embed_filter (pkg-config) differs from the in-tree filter"
echo "test-install: pkg-config build: same output"
