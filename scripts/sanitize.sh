#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer over the whole test suite: one clang build of
# every test program, the executable (for the tests/cli end-to-end tests) and the fuzz targets
# (the same instrumented libraries serve scripts/fuzz.sh), then ctest. Any sanitizer report
# fails its test (tests/sanitizers/env.sh). README "Fuzzing and sanitizers".
#   scripts/sanitize.sh [ctest arguments]     e.g. scripts/sanitize.sh -R cli_
#   SANITIZE_BUILD_ONLY=1 scripts/sanitize.sh only configures and builds.
# ASAN_BUILD_DIR (default: build-asan) and JOBS (default: 2) may be set in the environment.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${ASAN_BUILD_DIR:-build-asan}
jobs=${JOBS:-2}

bash scripts/sanitizer_build.sh asan "$build_dir"
[ "${SANITIZE_BUILD_ONLY:-0}" = 1 ] && exit 0
source tests/sanitizers/env.sh
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" --timeout 1800 "$@"
