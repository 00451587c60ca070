#!/usr/bin/env bash
# Installs every Debian package s2c needs to build, test, run and package.
# Idempotent: apt-get runs only when something on the list is missing.
# Usage: scripts/install-deps.sh   (as root, Debian 12)
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake pkg-config git ca-certificates file
  # physics, maths, images, meshes
  libmujoco-dev libqhull-dev libeigen3-dev libopencv-dev libassimp-dev
  # ArUco fiducials (cv::aruco) for the overhead-camera tracker (hardware/tracker, s2c tracker)
  libopencv-contrib-dev
  # LCM (lcm.pc needs glib) and its generator / log player
  liblcm-dev liblcm-bin libglib2.0-dev
  # headless and windowed rendering
  libegl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri libgl-dev libglfw3-dev libimgui-dev libstb-dev
  # command line, configs, storage, crypto
  libtinyxml2-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev libsqlite3-dev sqlite3 libssl-dev
  # zlib's crc32 for MCAP files (backend/comm/mcap.cpp, s2c trials export-log)
  zlib1g-dev
  # tests and benchmarks; clang + libFuzzer for the fuzz targets (make fuzz)
  libgtest-dev libgmock-dev libbenchmark-dev clang-14 libclang-rt-14-dev
  # figures and video
  gnuplot-nox ffmpeg
  # Debian package checks (the lintian test of tests/packaging)
  lintian
  # man pages made from --help at build time; numpy reads `s2c ckpt export`'s .npz (tests/app/test_ckpt)
  help2man python3-numpy
  # the reference-client tests: npm installs @mcap/core (tests/trial: mcap_read.mjs reads an
  # exported round) and @foxglove/ws-protocol (tests/foxglove: foxglove_client.mjs), node runs them
  nodejs npm
  # DDS for the Go2 driver
  cyclonedds-dev cyclonedds-tools
  # MPI: `mpirun -np K s2c experiment` on a laptop or a cluster (backend/dist, docs/CLUSTER.md)
  libopenmpi-dev openmpi-bin
  # network namespaces for LCM multicast tests, virtual display for window tests
  iproute2 util-linux xvfb xauth
  # the robot's CPU (tests/cross): aarch64 cross compiler (with libc6-dev-arm64-cross),
  # qemu-aarch64, and the arm64 libcrypto checkpoints need (Debian multiarch;
  # never libyaml-cpp-dev:arm64: it is not co-installable and removes the amd64 one)
  g++-aarch64-linux-gnu qemu-user libssl-dev:arm64
  # `s2c foxglove` (backend/foxglove): websocketpp, header-only, over standalone asio
  libwebsocketpp-dev libasio-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
# A nodejs from elsewhere (NodeSource's) carries its own npm and conflicts with Debian's npm package.
if command -v npm >/dev/null 2>&1; then
  keep=(); for p in "${missing[@]}"; do [ "$p" = npm ] || keep+=("$p"); done; missing=("${keep[@]}")
fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages: ${missing[*]} (run as root to install them)" >&2
  exit 1
fi

echo "install-deps: installing ${#missing[@]} missing package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# A NAME:ARCH package needs its architecture enabled before apt-get update.
for p in "${missing[@]}"; do
  case "$p" in *:*) dpkg --print-foreign-architectures | grep -qx "${p##*:}" || dpkg --add-architecture "${p##*:}" ;; esac
done
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
