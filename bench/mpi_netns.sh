#!/usr/bin/env bash
# The decomposition over a measured network (issue 15 item 4, docs/ddm.md "Benchmark"): R MPI
# ranks, each in its own network namespace, joined through a bridge by veth links shaped with
# netem (latency and rate, both directions), OpenMPI's TCP transport over those links only.
# For every R x K it renders the built-in nave and reports, from the render's --stats: wall
# time, records, bytes and messages between ranks, bulk-synchronous rounds or asynchronous
# termination waves, and per-rank message and I/O stall seconds, beside the cluster model of
# bench/bench_ddm.cpp (64 KiB messages, bytes / rate, plus the link latency per round and
# peer), for each exchange mode asked (--exchange, docs/ddm.md "Exchange between ranks").
#
#   bench/mpi_netns.sh [--delay 0.1ms] [--rate 1gbit] [--ranks "1 2 4"] [--domains "1 2 4 8 16"]
#                      [--spp 4] [--size 320x180] [--bays 6] [--exchange "async bulk"]
#                      [--vitrail build/bin/vitrail]
#
# Needs root (ip netns, tc), OpenMPI and iproute2; netem for the latency (without it, tbf
# shapes the rate alone, and the script says so). It creates only names carrying its own
# process id (namespaces vtn<pid>_<i>, bridge vtb<pid>, links vth<pid>_<i>) in 10.231.0.0/24
# and removes them on exit, also when interrupted. On a 2-core machine the wall speed-up
# cannot show; the stalls and bytes over a real TCP stack can.
set -euo pipefail
cd "$(dirname "$0")/.."

delay=0.1ms rate=1gbit ranks="1 2 4" domains="1 2 4 8 16" spp=4 size=320x180 bays=6 modes="async bulk"
vitrail=build/bin/vitrail
while [ $# -gt 0 ]; do
  case "$1" in
    --delay) delay=$2; shift 2 ;;
    --rate) rate=$2; shift 2 ;;
    --ranks) ranks=$2; shift 2 ;;
    --domains) domains=$2; shift 2 ;;
    --spp) spp=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --bays) bays=$2; shift 2 ;;
    --exchange) modes=$2; shift 2 ;;
    --vitrail) vitrail=$2; shift 2 ;;
    *) echo "mpi_netns: unknown option $1" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "mpi_netns: needs root (network namespaces)" >&2; exit 2; }
[ -x "$vitrail" ] || { echo "mpi_netns: $vitrail: not built (cmake --build build --target vitrail)" >&2; exit 2; }
command -v mpirun >/dev/null || { echo "mpi_netns: mpirun not found (openmpi-bin)" >&2; exit 2; }
vitrail=$(cd "$(dirname "$vitrail")" && pwd)/$(basename "$vitrail")
width=${size%x*} height=${size#*x}
max_r=1
for r in $ranks; do [ "$r" -gt "$max_r" ] && max_r=$r; done

id=$$ net=10.231.0
bridge=vtb$id
work=$(mktemp -d)
cleanup() {
  for i in $(seq 1 "$max_r"); do
    ip netns del "vtn${id}_$i" 2>/dev/null || true
    ip netns del "vtn${id}_probe" 2>/dev/null || true
    ip link del "vth${id}_$i" 2>/dev/null || true
  done
  ip link del "$bridge" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# netem or, without it, tbf (rate only).
shaper=netem
ip netns add "vtn${id}_probe"
ip -n "vtn${id}_probe" link set lo up
ip netns exec "vtn${id}_probe" tc qdisc add dev lo root netem delay 1ms 2>/dev/null || shaper=tbf
ip netns del "vtn${id}_probe"
if [ "$shaper" = tbf ]; then
  echo "mpi_netns: this kernel has no netem: the links are rate-limited (tbf) and the latency is the veth's own"
  delay=0us
fi

# The bridge (mpirun's side, 10.231.0.1) and one namespace per rank (10.231.0.1x).
ip link add "$bridge" type bridge
ip addr add "$net.1/24" dev "$bridge"
ip link set "$bridge" up
for i in $(seq 1 "$max_r"); do
  ns=vtn${id}_$i host_end=vth${id}_$i
  ip netns add "$ns"
  ip link add "$host_end" type veth peer name eth0 netns "$ns"
  ip link set "$host_end" master "$bridge" up
  ip -n "$ns" addr add "$net.$((10 + i))/24" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$ns" link set lo up
  # Both directions of the link: into the namespace (host end) and out of it (eth0). netem
  # where the kernel has it; otherwise (some kernels are built without sch_netem) a token
  # bucket for the rate alone, and the latency is only the veth's own (tens of us).
  for dev in "$host_end" "$ns:eth0"; do
    run=() d=$dev
    case "$dev" in *:*) run=(ip netns exec "${dev%%:*}"); d=${dev#*:} ;; esac
    if [ "$shaper" = netem ]; then
      "${run[@]}" tc qdisc add dev "$d" root netem delay "$delay" rate "$rate"
    else
      "${run[@]}" tc qdisc add dev "$d" root tbf rate "$rate" burst 256kb latency 50ms
    fi
  done
done

# OpenMPI starts its daemons through this "remote shell": the host is a namespace's address.
cat >"$work/agent" <<EOF
#!/bin/sh
while [ \$# -gt 0 ] && [ "\${1#-}" != "\$1" ]; do shift; done
host=\$1; shift
i=\${host##*.}; i=\$((i - 10))
exec ip netns exec vtn${id}_\$i sh -c "\$*"
EOF
chmod +x "$work/agent"

mpi=(mpirun --allow-run-as-root --oversubscribe
     --mca plm_rsh_agent "$work/agent" --mca plm_rsh_no_tree_spawn 1
     --mca btl tcp,self --mca btl_tcp_if_include "$net.0/24" --mca oob_tcp_if_include "$net.0/24")
scene=(render --width "$width" --height "$height" --spp "$spp" --bays "$bays" --threads 1 -q)

# The model's figures from the link: rate in bytes/s and latency in s.
rate_bps=$(python3 -c "
import re,sys
m=re.fullmatch(r'([0-9.]+)([kmg]?)bit','$rate'.lower()); v=float(m.group(1))*{'':1,'k':1e3,'m':1e6,'g':1e9}[m.group(2)]
print(v/8)")
delay_s=$(python3 -c "
import re
m=re.fullmatch(r'([0-9.]+)(us|ms|s)','$delay'); print(float(m.group(1))*{'us':1e-6,'ms':1e-3,'s':1}[m.group(2)])")

echo "mpi_netns: nave of $bays bays, ${width}x${height}, $spp spp, 1 thread per rank; link $rate, $delay each way"
printf "%3s %3s %5s %8s %10s %12s %9s %7s %14s %14s %12s\n" R K mode wall_s records bytes messages rounds \
  message_s_max io_stall_s_max model_comm_s
for R in $ranks; do
  for K in $domains; do
    [ "$K" -ge "$R" ] || continue
    for mode in $modes; do
      [ "$R" -gt 1 ] || [ "$mode" = "${modes%% *}" ] || continue  # one process: no exchange
      out=$work/r${R}_k${K}_$mode
      if [ "$R" -eq 1 ]; then
        ip netns exec "vtn${id}_1" "$vitrail" "${scene[@]}" --domains "$K" --stats "$out.json" -o "$out.exr"
      else
        hosts=$(for i in $(seq 1 "$R"); do printf "%s.%d:1," "$net" $((10 + i)); done)
        timeout 600 "${mpi[@]}" -np "$R" --host "${hosts%,}" "$vitrail" "${scene[@]}" --domains "$K" --exchange "$mode" \
          --stats "$out.json" -o "$out.exr" </dev/null
      fi
      python3 - "$out.json" "$R" "$K" "$rate_bps" "$delay_s" "$mode" <<'PY'
import json, math, sys
j = json.load(open(sys.argv[1])); R, K = int(sys.argv[2]), int(sys.argv[3])
rate, delay, mode = float(sys.argv[4]), float(sys.argv[5]), sys.argv[6] if int(sys.argv[2]) > 1 else "-"
d = j.get("ddm", {})
per = d.get("per_rank", [])
records = sum(p.get("records_sent", 0) for p in per)
nbytes = sum(p.get("bytes_sent", 0) for p in per)
messages = sum(p.get("messages_sent", 0) for p in per)
rounds = d.get("rounds", d.get("termination_waves", 0))  # asynchronous: waves
msg = max((p.get("message_s", 0) for p in per), default=0.0)
io = max((p.get("io_stall_s", 0) for p in per), default=0.0)
# bench_ddm's model per rank: 64 KiB messages, bytes / rate; plus, bulk-synchronous, one
# exchange with every peer per round at the link's round-trip time.
model = 0.0
for p in per:
    b = p.get("bytes_sent", 0)
    model = max(model, math.ceil(b / 65536) * 50e-6 + b / rate + (rounds * (R - 1) * 2 * delay if mode == "bulk" else 0))
print(f"{R:3d} {K:3d} {mode:>5s} {j['wall_s']:8.2f} {records:10.0f} {nbytes:12.0f} {messages:9.0f} {rounds:7d} {msg:14.3f} {io:14.3f} {model:12.3f}")
PY
    done
  done
done
# The images are the same whatever R and K (the film sums in integers): check it here too.
ref=""
for f in "$work"/r*_k*_*.exr; do
  if [ -z "$ref" ]; then ref=$f; elif ! cmp -s "$ref" "$f"; then echo "mpi_netns: $f differs from $ref" >&2; exit 1; fi
done
echo "mpi_netns: every image identical"
