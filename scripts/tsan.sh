#!/usr/bin/env bash
# ThreadSanitizer over the threading, determinism and decomposition tests: the render, photon
# and ddm test programs and the end-to-end tests of render, photon and ddm (the executable is
# built with TSan too). Only those programs are built. Any report fails its test
# (tests/sanitizers/env.sh). README "Fuzzing and sanitizers".
#   scripts/tsan.sh [ctest arguments]
# TSAN_BUILD_DIR (default: build-tsan) and JOBS (default: 2) may be set in the environment.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${TSAN_BUILD_DIR:-build-tsan}
jobs=${JOBS:-2}
programs=(vitrail_render_tests vitrail_photon_tests vitrail_ddm_tests
          vitrail_cli_render_cli_test vitrail_cli_photon_cli_test vitrail_cli_ddm_cli_test)
labels='^(render|photon|ddm|cli_render_cli_test|cli_photon_cli_test|cli_ddm_cli_test)$'

bash scripts/sanitizer_build.sh tsan "$build_dir" vitrail "${programs[@]}"
source tests/sanitizers/env.sh

# Left out: the statistical cross-checks of photon and sppm against the path tracer
# (*MatchesPathTracer, *AgreeWithPath*): they test estimates, not threads, and under TSan each
# runs past the tests' 600 s limit (measured 2026-12-18: seven of them, 600 s each without a
# report). The threaded photon, map and camera passes they use run in the determinism tests
# kept here.
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -L "$labels" -E 'MatchesPathTracer|AgreeWithPath' "$@"
