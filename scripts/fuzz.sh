#!/usr/bin/env bash
# Bounded libFuzzer runs of the targets of fuzz/ (README "Fuzzing and sanitizers"), built in the
# ASan + UBSan folder of scripts/sanitize.sh. Each target starts from its seeds (fuzz/corpus/
# <target>/, never written to) and a working corpus kept in the build folder; any crash,
# sanitizer report, leak, time-out (-timeout), memory blow-up (-rss_limit_mb) or broken check
# fails the run. Findings: <build>/fuzz/findings/<target>/, logs: <build>/fuzz/logs/<target>.log.
#   scripts/fuzz.sh [target...]        default: the targets of the CI list below
# ASAN_BUILD_DIR (default build-asan).
# Two modes:
#  - the CI run (default): each target replays a fixed mutation sequence, libFuzzer's -seed=1
#    and a fixed number of runs per target (ci_runs below, about 30 s each on a 2-core machine),
#    from the seeds only (the grown corpus is not read). The same commit explores the same
#    inputs on every machine, so CI fails on a change, not on the luck of a random seed; the
#    sequence was run clean before each commit that changes a reader.
#  - an exploratory run: FUZZ_SECONDS=N runs each target N seconds from a random seed and the
#    grown corpus (README "Fuzzing and sanitizers"); its findings are fixed and their inputs
#    added to fuzz/corpus/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${ASAN_BUILD_DIR:-build-asan}
seconds=${FUZZ_SECONDS:-}
declare -A ci_runs=([time]=1000000 [spectrum_csv]=300000 [ior_yaml]=80000 [scene_json]=100000
                    [partition]=60000 [mesh_obj]=400 [mesh_ply]=250000 [mesh_gltf]=2000 [mesh_glb]=100000
                    [mesh_stl]=100000 [mhdri]=200000 [photon_file]=200000)

# The CI list: every target (mesh_ply reads through vitrail's strict PLY reader, io/ply_reader.h;
# a .glb's chunk lengths are checked against the file size before Assimp sees it).
ci_targets=(time spectrum_csv ior_yaml scene_json partition mesh_obj mesh_ply mesh_gltf mesh_glb mesh_stl mhdri photon_file)
# Targets run with VITRAIL_FUZZ_LENIENT=1 (fuzz/common.h: exceptions other than InputError and
# broken checks tolerated, crashes and sanitizer reports still fail): none by default, every known
# finding of issue 17 is fixed; FUZZ_LENIENT_TARGETS="t1 t2" sets the list.
lenient_targets=(${FUZZ_LENIENT_TARGETS-})

targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${ci_targets[@]}")
missing=()
for t in "${targets[@]}"; do [ -x "$build_dir/fuzz/fuzz_$t" ] || missing+=("fuzz_$t"); done
[ ${#missing[@]} -eq 0 ] || bash scripts/sanitizer_build.sh asan "$build_dir" "${missing[@]}"
source tests/sanitizers/env.sh

failed=()
total=0
for t in "${targets[@]}"; do
  grown="$build_dir/fuzz/corpus_grown/$t" findings="$build_dir/fuzz/findings/$t" log="$build_dir/fuzz/logs/$t.log"
  mkdir -p "$grown" "$findings" "$(dirname "$log")"
  args=(-timeout=25 -rss_limit_mb=2048 -malloc_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$findings/")
  corpora=("$grown" "fuzz/corpus/$t")
  if [ -n "$seconds" ]; then
    args+=(-max_total_time="$seconds")
  else
    # Fixed sequence; the time bound only guards against a machine far slower than this kind.
    args+=(-seed=1 -runs="${ci_runs[$t]:-10000}" -max_total_time=300)
    rm -rf "$grown" && mkdir -p "$grown"
  fi
  [ -f "fuzz/dict/$t.dict" ] && args+=(-dict="fuzz/dict/$t.dict")
  # Assimp leaks inside its readers on most inputs (tests/sanitizers/lsan.supp): a leak check
  # after every such input would cost more than the input. LeakSanitizer still checks the
  # whole run once at exit.
  case "$t" in mesh_*) args+=(-detect_leaks=0) ;; esac
  lenient=0
  for l in "${lenient_targets[@]}"; do [ "$l" = "$t" ] && lenient=1; done
  rc=0
  VITRAIL_FUZZ_LENIENT=$lenient "$build_dir/fuzz/fuzz_$t" "${args[@]}" "${corpora[@]}" \
    </dev/null >"$log" 2>&1 || rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  runs=${runs:-0}
  total=$((total + runs))
  if [ "$rc" -ne 0 ]; then
    failed+=("$t")
    echo "fuzz: $t: FINDING (exit $rc) after $runs runs; input in $findings/, log $log:"
    grep -E "ERROR|SUMMARY|check failed|not an InputError|#[0-9]+ 0x|==[0-9]+==" "$log" | head -40 || true
  else
    echo "fuzz: $t: $runs runs${seconds:+ in $seconds s}, no finding$([ $lenient = 1 ] && echo ' (lenient)')"
  fi
done
echo "fuzz: $total runs in total over ${#targets[@]} targets"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in: ${failed[*]}" >&2
  exit 1
fi
