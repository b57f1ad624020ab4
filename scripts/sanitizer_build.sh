#!/usr/bin/env bash
# Configures and builds an instrumented build folder with clang (used by scripts/sanitize.sh,
# scripts/fuzz.sh and scripts/tsan.sh):
#   scripts/sanitizer_build.sh asan DIR [targets...]   ASan + UBSan + libFuzzer coverage
#   scripts/sanitizer_build.sh tsan DIR [targets...]   ThreadSanitizer
# Without targets, everything but the benchmarks. -O1 with line tables: stack traces name
# file:line; assertions stay on.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=$1
build_dir=$2
shift 2
jobs=${JOBS:-2}
case "$kind" in
  asan) options=(-DVITRAIL_SANITIZE=ON -DVITRAIL_FUZZ=ON) ;;
  tsan) options=(-DVITRAIL_SANITIZE_THREAD=ON) ;;
  *) echo "usage: scripts/sanitizer_build.sh asan|tsan DIR [targets...]" >&2; exit 2 ;;
esac
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DVITRAIL_BUILD_BENCH=OFF \
  "${launcher[@]}" "${options[@]}"
if [ $# -gt 0 ]; then
  cmake --build "$build_dir" -j "$jobs" --target "$@"
else
  cmake --build "$build_dir" -j "$jobs"
fi
