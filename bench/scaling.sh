#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# N and thread scaling of granbench alone (docs/performance.md): cost per disk-step from N = 1e3 to 1e6 for both
# scenes, one and two threads, REPS alternating runs per row (medians), about STEPS_BUDGET particle-steps per run.
#   bench/scaling.sh build/app/granbench
# SKIN (default 0.3): the neighbour-list skin of every run, a number in sigma or "auto" (docs/performance.md).
set -euo pipefail
GB=${1:?usage: bench/scaling.sh path/to/granbench}
REPS=${REPS:-5}
STEPS_BUDGET=${STEPS_BUDGET:-20000000}
SKIN=${SKIN:-0.3}
CONFIGS=${CONFIGS:-"1000:1 10000:1 100000:1 1000000:1 10000:2 100000:2 1000000:2"}
OUT=$(mktemp /tmp/granbench-scaling.XXXXXX.tsv)
echo "scaling: $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg) (shared machine: medians)" >&2
for rep in $(seq 1 "$REPS"); do
  for scene in approach jammed; do
    for cfg in $CONFIGS; do
      IFS=: read -r n threads <<<"$cfg"
      steps=$(( STEPS_BUDGET / n )); (( steps < 10 )) && steps=10
      "$GB" bench --scene "$scene" --n "$n" --steps "$steps" --threads "$threads" --skin "$SKIN" --json |
        python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["scene"], d["n"], d["threads"], d["particle_steps_per_s"], d["cpu_seconds"]/d["seconds"], d["bytes_per_disk"], d["contacts_per_disk"], sep="\t")' >>"$OUT"
    done
  done
done
python3 - "$OUT" <<'PY'
import statistics, sys
rows = [l.split("\t") for l in open(sys.argv[1]).read().splitlines()]
keys = []
for r in rows:
    k = (r[0], int(r[1]), int(r[2]))
    if k not in keys: keys.append(k)
keys.sort()
ref = {}
for k in keys:
    if k[1] == 10000 and k[2] == 1:
        ref[k[0]] = statistics.median(float(r[3]) for r in rows if (r[0], int(r[1]), int(r[2])) == k)
one = {}
print(f"{'scene':<9} {'N':>8} {'thr':>3} {'steps/s':>10} {'ns/disk-step':>12} {'vs N=1e4':>8} {'vs 1 thr':>8} {'cpu/wall':>8} {'B/disk':>7} {'contacts':>8}")
for k in keys:
    sel = [r for r in rows if (r[0], int(r[1]), int(r[2])) == k]
    rate = statistics.median(float(r[3]) for r in sel)
    if k[2] == 1: one[(k[0], k[1])] = rate
    vs1 = rate / one[(k[0], k[1])] if (k[0], k[1]) in one else float("nan")
    print(f"{k[0]:<9} {k[1]:>8} {k[2]:>3} {rate:>10.3e} {1e9 / rate * k[2]:>12.2f} {ref[k[0]] / rate if k[2] == 1 else float('nan'):>8.2f} "
          f"{vs1:>8.2f} {statistics.median(float(r[4]) for r in sel):>8.2f} {float(sel[0][5]):>7.1f} {float(sel[0][6]):>8.3f}")
PY
echo "scaling: raw runs in $OUT (ns/disk-step is per thread: wall time x threads / particle-steps)" >&2
