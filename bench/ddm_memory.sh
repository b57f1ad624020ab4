#!/usr/bin/env bash
# Peak memory per MPI rank against the number of ranks (issue #5, docs/ddm.md "Benchmark"): partitions a
# large generated nave into K sub-domains, renders a tiny image of the partition folder under
# `mpirun -np R` for each R, and prints each rank's peak RSS (--stats, ddm.per_rank) next to
# the scene's resident size / R and the sub-models the rank owns (k % R == r). Prints figures,
# asserts nothing. Needs mpirun (Open MPI) and python3 (to read the JSON files).
#
#   bench/ddm_memory.sh [--vitrail EXE] [--bays N] [--domains K] [--ranks "1 2 4"]
#                       [--files] [--keep] [--work DIR]
#
#   --vitrail EXE   the executable (default: build/bin/vitrail beside this script's checkout)
#   --bays N        bays of the nave (default 140: about 1.5 million triangles)
#   --domains K     sub-domains (default 8)
#   --ranks LIST    rank counts (default "1 2 4"); R = 1 is a plain process (threads mode)
#   --files         partition `vitrail generate nave` files (nave.json + nave.obj) instead of
#                   the built-in nave (the same scene; the OBJ import makes partitioning slower)
#   --work DIR      scratch folder (default: a new temporary folder, removed at the end)
#   --keep          keep the scratch folder
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
exe="$here/build/bin/vitrail"
bays=140
domains=8
ranks="1 2 4"
files=0
keep=0
work=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --vitrail) exe=$2; shift 2 ;;
    --bays) bays=$2; shift 2 ;;
    --domains) domains=$2; shift 2 ;;
    --ranks) ranks=$2; shift 2 ;;
    --files) files=1; shift ;;
    --keep) keep=1; shift ;;
    --work) work=$2; shift 2 ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    *) echo "ddm_memory.sh: unknown argument '$1' (--help)" >&2; exit 2 ;;
  esac
done
[[ -x "$exe" ]] || { echo "ddm_memory.sh: $exe is not an executable (build vitrail, or --vitrail EXE)" >&2; exit 2; }
command -v mpirun >/dev/null || { echo "ddm_memory.sh: mpirun not found" >&2; exit 2; }
command -v python3 >/dev/null || { echo "ddm_memory.sh: python3 not found" >&2; exit 2; }
if [[ -z "$work" ]]; then
  work=$(mktemp -d)
  [[ $keep == 1 ]] || trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"
mpi=(mpirun --oversubscribe -np)
[[ $(id -u) == 0 ]] && mpi=(mpirun --allow-run-as-root --oversubscribe -np)
tiny=(--width 16 --height 16 --spp 1 --threads 1 -q --owners round-robin)  # owned = k % R below

# The partition.
part="$work/part"
rm -rf "$part"
if [[ $files == 1 ]]; then
  "$exe" generate nave --bays "$bays" -o "$work/nave" >/dev/null
  "$exe" partition "$work/nave/nave.json" --domains "$domains" -q -o "$part"
else
  "$exe" partition --bays "$bays" --domains "$domains" -q -o "$part"
fi

# The fixed overhead: a rank of a 1-bay nave (a few MiB of geometry) under mpirun -np 2.
small="$work/small"
rm -rf "$small"
"$exe" partition --bays 1 --domains 2 -q -o "$small"
"${mpi[@]}" 2 "$exe" render "$small" "${tiny[@]}" -o "$work/small.exr" --stats "$work/small.json" >/dev/null

for r in $ranks; do
  if [[ $r == 1 ]]; then
    "$exe" render "$part" "${tiny[@]}" -o "$work/img_$r.exr" --stats "$work/stats_$r.json" >/dev/null
  else
    "${mpi[@]}" "$r" "$exe" render "$part" "${tiny[@]}" -o "$work/img_$r.exr" --stats "$work/stats_$r.json" >/dev/null
  fi
done

python3 - "$work" "$ranks" <<'EOF'
import json, sys
work, ranks = sys.argv[1], [int(r) for r in sys.argv[2].split()]
MiB = 1048576.0
d = json.load(open(f"{work}/part/partition.json"))
subs = d["sub_models"]
K = len(subs)
total = sum(s["resident_bytes"] for s in subs) / MiB
disk = sum(s["file_bytes"] for s in subs) / MiB
rep = d.get("replicated", {}).get("file_bytes", 0) / MiB
def rank_peaks(path):
    dd = json.load(open(path))["ddm"]
    per = [p["peak_rss_mib"] for p in dd.get("per_rank", [])]
    return per or [dd["peak_rss_mib"]]
fixed = max(rank_peaks(f"{work}/small.json"))
print(f"scene: {d['scene_triangles']} triangles, K = {K}; sub-models {total:.1f} MiB resident "
      f"({disk:.1f} MiB on disk, {d['duplicated_triangles']} duplicated triangles); replicated part {rep:.2f} MiB")
print(f"fixed overhead: {fixed:.1f} MiB per rank (a 1-bay nave under mpirun -np 2)")
print(f"{'ranks':>5}  {'peak RSS/rank max':>17}  {'mean':>7}  {'scene/R':>8}  {'owned max':>9}  {'max - owned':>11}   (MiB)")
for R in ranks:
    peaks = rank_peaks(f"{work}/stats_{R}.json")
    owned = [sum(subs[k]["resident_bytes"] for k in range(K) if k % R == r) / MiB for r in range(R)]
    print(f"{R:>5}  {max(peaks):>17.1f}  {sum(peaks) / len(peaks):>7.1f}  {total / R:>8.1f}  {max(owned):>9.1f}  "
          f"{max(p - o for p, o in zip(peaks, owned)):>11.1f}")
EOF
