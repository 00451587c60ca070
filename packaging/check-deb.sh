#!/bin/sh
# Checks a built s2c .deb without installing it (never `dpkg -i` on a
# development machine): extracts it with `dpkg -x` into a temporary root and,
# in a private mount namespace (root: unshare -m), hides the source tree (the
# binary's first asset candidate) and lays the extracted /usr over /usr, so
# the binary runs exactly as installed and must find /usr/share/s2c/assets
# through its compiled-in install path. Nothing outside the namespace changes.
#
# Usage: packaging/check-deb.sh [build-deb/s2c_VERSION_ARCH.deb]
set -eu

src=$(cd "$(dirname "$0")/.." && pwd)
deb=${1:-$(ls "$src"/build-deb/s2c_*.deb 2>/dev/null | head -1)}
[ -f "$deb" ] || { echo "check-deb: no .deb (run make deb first)" >&2; exit 2; }
deb=$(cd "$(dirname "$deb")" && pwd)/$(basename "$deb")

if [ "${S2C_CHECK_DEB_INNER:-}" != 1 ]; then
  root=$(mktemp -d /tmp/s2c-deb-root.XXXXXX)
  trap 'rm -rf "$root"' EXIT
  dpkg-deb -I "$deb" | sed -n 's/^ \(Package\|Version\|Depends\|Recommends\):/\1:/p'
  dpkg -x "$deb" "$root"
  echo "check-deb: extracted $(find "$root" -type f | wc -l) files into $root"
  S2C_CHECK_DEB_INNER=1 S2C_CHECK_DEB_ROOT=$root S2C_CHECK_DEB_SRC=$src unshare -m "$0" "$deb"
  echo "check-deb: all checks passed"
  exit 0
fi

# --- inside the private mount namespace ---
unset S2C_ASSETS
root=$S2C_CHECK_DEB_ROOT
mount --make-rprivate /
mount -t tmpfs none "$S2C_CHECK_DEB_SRC"
cd /tmp
for f in usr/bin/s2c usr/share/s2c/assets/robots/go2.xml usr/share/s2c/assets/world/field.xml \
         usr/share/applications/s2c-ui.desktop usr/share/s2c/packaging/s2c-console.service \
         usr/share/doc/s2c/BENCHMARKS.md; do
  [ -e "$root/$f" ] || { echo "check-deb: missing /$f" >&2; exit 1; }
done
if "$root/usr/bin/s2c" sim --episodes 1 >/tmp/s2c-check-deb.$$ 2>&1; then
  echo "check-deb: the binary found assets with the source tree hidden and nothing installed" >&2
  exit 1
fi
echo "check-deb: without the package over /usr: $(tail -1 /tmp/s2c-check-deb.$$)"
rm -f /tmp/s2c-check-deb.$$
mount -t overlay overlay -o "lowerdir=$root/usr:/usr" /usr
echo "check-deb: $(command -v s2c): $(s2c --version)"
s2c --help >/dev/null
s2c sim --episodes 2
s2c sim --robot go2 --opponent go2 --episodes 2 | tail -3
# Headless rendering through the package's dependencies (EGL, Mesa, OpenCV/FFmpeg).
out=$(mktemp -d /tmp/s2c-check-deb-render.XXXXXX)
s2c sim --episodes 1 --record "$out/traj.csv" >/dev/null
s2c render --trajectory "$out/traj.csv" --out "$out/round.mp4" --width 320 --height 240 >/dev/null
[ -s "$out/round.mp4" ] || { echo "check-deb: s2c render wrote no video" >&2; exit 1; }
echo "check-deb: s2c render --trajectory wrote $(stat -c %s "$out/round.mp4") bytes of MP4"
rm -rf "$out"
