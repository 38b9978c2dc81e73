#!/usr/bin/env bash
# Installs the Debian packages rampmerge needs that are missing, then configures and builds.
#
# Usage: tools/install.sh [--with-bench] [--with-fuzz] [--no-build] [--build-dir DIR]
#   --with-bench   also install the benchmark baselines (libtorch-dev, python3-torch, ffmpeg)
#                  and build bench/ (RAMPMERGE_BUILD_BENCH=ON)
#   --with-fuzz    also install clang-14 and libclang-rt-14-dev, for tools/fuzz.sh (libFuzzer)
#   --no-build     only install packages
#   --build-dir    build directory (default: build)
#
# Idempotent: packages already installed are skipped, and an existing build directory is reused.
# Works as root (CI, containers) or as a user with sudo.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir="$here/build"
with_bench=0
with_fuzz=0
do_build=1
while [ $# -gt 0 ]; do
  case "$1" in
    --with-bench) with_bench=1 ;;
    --with-fuzz) with_fuzz=1 ;;
    --no-build) do_build=0 ;;
    --build-dir) build_dir=$(realpath -m "$2"); shift ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "install.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
  shift
done

packages=(
  build-essential cmake pkg-config git
  sumo sumo-tools
  libeigen3-dev libspdlog-dev libfmt-dev libgtest-dev libgmock-dev libexpat1-dev libpng-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  python3 python3-numpy python3-matplotlib python3-dev pybind11-dev python3-pytest
  xvfb clang-format
  libopenmpi-dev openmpi-bin
)
if [ "$with_bench" = 1 ]; then
  packages+=(libbenchmark-dev libtorch-dev python3-torch ffmpeg)
fi
if [ "$with_fuzz" = 1 ]; then
  packages+=(clang-14 libclang-rt-14-dev)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -gt 0 ]; then
  echo "install.sh: installing ${missing[*]}"
  sudo=""
  if [ "$(id -u)" != 0 ]; then
    command -v sudo >/dev/null || { echo "install.sh: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    sudo=sudo
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install.sh: all packages present"
fi

[ "$do_build" = 1 ] || exit 0

export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
bench=OFF; [ "$with_bench" = 1 ] && bench=ON
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DRAMPMERGE_BUILD_BENCH=$bench >/dev/null
cmake --build "$build_dir" -j "$jobs"
