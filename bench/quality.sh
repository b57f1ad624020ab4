#!/usr/bin/env bash
# Colour and luminance noise of the built-in nave at equal CPU time (issue 13, "Spectral
# importance sampling"): renders a converged path-traced reference and a few short renders per
# binary, then prints bench_quality's figures (relative RMSE of X, Y, Z per pixel and over 8x8
# blocks, RMS chromaticity error, bias of the mean) and the CPU seconds of each render, and the
# RMSE scaled to equal CPU (x sqrt(cpu / mean cpu of all short renders)).
#
#   bench/quality.sh BUILD [OTHER_VITRAIL ...]
#     BUILD: a build folder (its bin/vitrail and bench/bench_quality); OTHER_VITRAIL: more
#     binaries to compare (e.g. one built from an earlier commit, or a script that runs one with
#     an option: `exec vitrail "$@" --integrator sppm`). Environment: W, H (96 x 54),
#     REF_SPP (2048), SPP (32), SEEDS (3), THREADS (2), INTEGRATOR (path), OUT (a temp folder),
#     SCENE (a scene file; default: the nave below).
# The scene is written once by BUILD's `vitrail generate nave` and rendered by every binary,
# so all see the same materials (or SCENE, e.g. ../shared/scenes/sibenik/vitrail_sibenik.json). Figures depend on the machine's load only through the CPU
# seconds (user + sys).
set -euo pipefail
build=$1
shift
vitrail=$build/bin/vitrail
quality=$build/bench/bench_quality
W=${W:-96} H=${H:-54} REF_SPP=${REF_SPP:-2048} SPP=${SPP:-32} SEEDS=${SEEDS:-3} THREADS=${THREADS:-2}
INTEGRATOR=${INTEGRATOR:-path}
out=${OUT:-$(mktemp -d)}
mkdir -p "$out"
if [[ -n ${SCENE:-} ]]; then
    scene=$SCENE
else
    "$vitrail" generate nave -o "$out/nave" >/dev/null
    scene=$out/nave/nave.json
fi
common=(--width "$W" --height "$H" --threads "$THREADS" -q)

cpu_of() {  # cpu seconds of a command (user + sys, its children's included)
    local t
    t=$(mktemp)
    /usr/bin/time -o "$t" -f '%U %S' "$@" >/dev/null 2>&1
    awk '{print $1 + $2}' "$t"
    rm -f "$t"
}

if [[ ! -f $out/ref.exr ]]; then
    c=$(cpu_of "$vitrail" render "$scene" "${common[@]}" --integrator path --spp "$REF_SPP" -o "$out/ref.exr")
    echo "reference: path $REF_SPP spp, $c CPU-s"
fi
bins=("$vitrail" "$@")
images=()
declare -A cpu
for i in "${!bins[@]}"; do
    for s in $(seq 1 "$SEEDS"); do
        img=$out/b${i}_s${s}.exr
        cpu[$img]=$(cpu_of "${bins[$i]}" render "$scene" "${common[@]}" --integrator "$INTEGRATOR" --spp "$SPP" \
            --seed "$s" -o "$img")
        images+=("$img")
    done
done
for i in "${!bins[@]}"; do echo "b$i = ${bins[$i]}"; done
"$quality" "$out/ref.exr" "${images[@]}" | while read -r line; do
    f=${line%% *}
    if [[ -n ${cpu[$f]:-} ]]; then echo "$line  cpu ${cpu[$f]}"; else echo "$line"; fi
done
echo "images in $out"
