#!/usr/bin/env bash
# vitrail set-up on Debian 12: installs the Debian packages vitrail builds with (only when
# some are missing), configures and builds (CMake, Release, -j2), then
#   scripts/setup.sh render   renders the built-in nave to nave.png
#   scripts/setup.sh test     runs the whole test suite (ctest)
#   scripts/setup.sh build    only builds
# (The sanitizer builds and fuzz targets: scripts/sanitize.sh, scripts/fuzz.sh, scripts/tsan.sh.)
# BUILD_DIR (default: build) and JOBS (default: 2) may be set in the environment.
set -euo pipefail
cd "$(dirname "$0")/.."

action=${1:-build}
build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-2}

packages=(
  build-essential cmake pkg-config git
  libembree-dev libtbb-dev libopenexr-dev libassimp-dev nlohmann-json3-dev libyaml-cpp-dev
  libcli11-dev libfmt-dev libpng-dev libstb-dev libnanoflann-dev
  libopenmpi-dev openmpi-bin libgtest-dev libgmock-dev libbenchmark-dev
  # optional at run time: the video of a --time-range sequence (io/video.h); installed so that
  # its test runs
  ffmpeg
  # scripts/sanitize.sh, fuzz.sh, tsan.sh (README "Fuzzing and sanitizers"): clang, its
  # sanitizer run-times and libFuzzer
  clang libclang-rt-14-dev libfuzzer-14-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build_dir" -j "$jobs"

case "$action" in
  build) ;;
  render)
    "$build_dir/bin/vitrail" render -o nave.png
    echo "setup: wrote $(pwd)/nave.png"
    ;;
  test)
    export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" --timeout 900
    ;;
  *) echo "usage: scripts/setup.sh [build|render|test]" >&2; exit 2 ;;
esac
