#!/bin/sh
# The Sibenik frame (../shared/scenes/sibenik/vitrail_sibenik.json: 384 x 256, 16 spp, path,
# max depth 5) rendered by vitrail and by Blender Cycles (the peers' script
# ../shared/peers/sibenik_cycles.py: the same camera, diffuse 0.6, transparent panes, 5800 K
# sun 40 degrees up from the west, 16 samples, 5 bounces), one after the other in one run,
# each as a whole process: CPU seconds (user + system, from /usr/bin/time) and wall seconds,
# plus Cycles' own reported render time. Run it once or twice, not in a loop: the machine is
# shared and Cycles takes several CPU seconds.
#
#   bench/peers/sibenik_vs_cycles.sh [BUILD_DIR] [THREADS] [SHARED_DIR]
#
# BUILD_DIR defaults to build, THREADS to 2, SHARED_DIR to ../shared (relative to the
# repository root). Needs Debian's blender package (apt-get install blender).
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
threads=${2:-2}
shared=${3:-$root/../shared}
scene=$shared/scenes/sibenik/vitrail_sibenik.json
obj=$shared/scenes/sibenik/sibenik.obj
script=$shared/peers/sibenik_cycles.py
for f in "$build/bin/vitrail" "$scene" "$obj" "$script"; do
    [ -e "$f" ] || { echo "sibenik_vs_cycles: $f not found" >&2; exit 2; }
done
command -v blender > /dev/null || { echo "sibenik_vs_cycles: blender not installed (apt-get install blender)" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

/usr/bin/time -f "%U %S %e" -o "$out/vitrail.time" \
    "$build/bin/vitrail" render "$scene" --threads "$threads" -o "$out/vitrail.exr" > "$out/vitrail.log" 2>&1
(cd "$out" && /usr/bin/time -f "%U %S %e" -o "$out/cycles.time" \
    blender -b --factory-startup --python-expr "exec(open('$script').read())" \
    -o "//cycles_####" -F OPEN_EXR -t "$threads" -f 1 -- "$obj" > "$out/cycles.log" 2>&1)

# Cycles prints "Time: MM:SS.ss (Saving: ...)" for the frame.
cycles_render=$(sed -n 's/.*Time: \([0-9:.]*\) (Saving.*/\1/p' "$out/cycles.log" | tail -1)
awk -v cr="$cycles_render" -v t="$threads" '
    function secs(s,  n, a) { n = split(s, a, ":"); return n == 2 ? a[1] * 60 + a[2] : (n == 3 ? a[1] * 3600 + a[2] * 60 + a[3] : s) }
    FNR == 1 && FILENAME ~ /vitrail/ { vu = $1 + $2; vw = $3 }
    FNR == 1 && FILENAME ~ /cycles/ { cu = $1 + $2; cw = $3 }
    END {
        c = secs(cr)
        printf "Sibenik 384x256, 16 spp, %d thread(s), whole processes\n", t
        printf "  vitrail: %.2f CPU s, %.2f wall s\n", vu, vw
        printf "  Cycles:  %.2f CPU s, %.2f wall s (its own render time %.2f s)\n", cu, cw, c
        printf "  vitrail / Cycles: CPU %.2fx, wall %.2fx, wall / Cycles render time %.2fx\n", vu / cu, vw / cw, (c > 0 ? vw / c : 0)
    }' "$out/vitrail.time" "$out/cycles.time"
