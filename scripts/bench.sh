#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Side-by-side speed of granbench and LAMMPS on the two bench scenes (docs/performance.md):
#   scripts/bench.sh build/app/granbench            (what `make bench` runs)
# For each (scene, N, threads) both codes run REPS times in alternation on the same scene (granbench writes it as a
# LAMMPS data file), same dt and steps; the table gives the medians of particle-steps/s of the time loop
# (set-up excluded in both: granbench times Simulation::advance, LAMMPS reports "Loop time"). LAMMPS runs on
# `threads` MPI ranks (this Debian build has no OPENMP package).
# Each repetition runs four, in this order: granbench at its default skin (0.3 sigma), granbench at GB_SKIN2
# (default "auto": the skin chosen from the scene, sim/neighbor/skin.hpp), LAMMPS at skin 0.3 (the same list as
# granbench's default) and LAMMPS at LMP_SKIN2 (default 0.1: tuned for the approach scene, whose lattice gaps of
# 0.26 sigma then stay out of its list). results.tsv keeps the first and the third (the report's bench chart);
# results-skin.tsv all four.
# Environment: REPS (default 5), CONFIGS ("scene:N:threads ..."), STEPS_BUDGET (particle-steps per run), MIN_STEPS
# (default 1000: shorter runs of 2 threads on this shared 2-CPU machine are at the mercy of one time slice), OUT (dir
# of the work files, default a temporary one), BENCH_OUT (default run/bench of the repository: where results.tsv is
# kept when every row is done, beside run/suite and run/full, so that `granbench report run/full` draws it).
set -euo pipefail

GB=${1:?usage: scripts/bench.sh path/to/granbench}
GB=$(realpath "$GB")
HERE=$(cd "$(dirname "$0")/.." && pwd)
REPS=${REPS:-5}
CONFIGS=${CONFIGS:-"approach:10000:1 jammed:10000:1 approach:100000:1 approach:100000:2 jammed:100000:1 jammed:100000:2"}
STEPS_BUDGET=${STEPS_BUDGET:-20000000}
OUT=${OUT:-$(mktemp -d /tmp/granbench-bench.XXXXXX)}
BENCH_OUT=${BENCH_OUT:-$HERE/run/bench}
XGT=11.93  # LAMMPS tangential damping x_gt: x_gt eta_n = beta = 1 at overlap 1e-3 (docs/performance.md)

LMP=$(command -v lmp || command -v lmp_serial || true)
if [[ -z "$LMP" ]]; then
  echo "bench: installing LAMMPS (Debian package lammps)" >&2
  if [[ $(id -u) -eq 0 ]]; then apt-get install -y lammps >&2; else sudo apt-get install -y lammps >&2; fi
  LMP=$(command -v lmp || command -v lmp_serial)
fi
# OpenMP and MPI wait policies are left at their defaults (spin, then sleep). On a machine busy with other work,
# OMP_WAIT_POLICY=passive can help granbench's threads (docs/performance.md).
MPIRUN=(mpirun --oversubscribe)
[[ $(id -u) -eq 0 ]] && MPIRUN+=(--allow-run-as-root)

mkdir -p "$OUT"
echo "bench: granbench $GB, LAMMPS $LMP, $REPS alternating runs per row, work files in $OUT" >&2
echo "bench: machine: $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg) (shared: figures are medians)" >&2

GB_SKIN2=${GB_SKIN2:-auto}
LMP_SKIN2=${LMP_SKIN2:-0.1}
results="$OUT/results.tsv"
skins="$OUT/results-skin.tsv"
printf 'scene\tn\tthreads\tsteps\tcode\trep\tparticle_steps_per_s\n' >"$results"
printf 'scene\tn\tthreads\tsteps\tcode\tskin\trep\tparticle_steps_per_s\tcpu_particle_steps_per_s\n' >"$skins"

for cfg in $CONFIGS; do
  IFS=: read -r scene n threads <<<"$cfg"
  steps=$(( STEPS_BUDGET / n ))
  (( steps < ${MIN_STEPS:-1000} )) && steps=${MIN_STEPS:-1000}
  data="$OUT/$scene-$n.data"
  meta=$("$GB" bench --scene "$scene" --n "$n" --write-lammps "$data")
  read -r dt w h < <(python3 -c 'import json,sys; m=json.loads(sys.argv[1]); print(m["dt"], m["box_width"], m["box_height"])' "$meta")
  xhi=$(python3 -c "print(repr($w - 1.0))")
  yhi=$(python3 -c "print(repr($h - 1.0))")
  for rep in $(seq 1 "$REPS"); do
    for gbskin in 0.3 "$GB_SKIN2"; do
      gbjson=$("$GB" bench --scene "$scene" --n "$n" --steps "$steps" --threads "$threads" --skin "$gbskin" --json)
      read -r rate used cpurate < <(python3 -c 'import json,sys; j=json.loads(sys.argv[1]); print(j["particle_steps_per_s"], "%.4g" % j["skin"], j["n"] * j["steps"] / j["cpu_seconds"])' "$gbjson")
      code=granbench; [[ $gbskin == 0.3 ]] || code=granbench_skin2
      [[ $code == granbench ]] && printf '%s\t%s\t%s\t%s\tgranbench\t%s\t%s\n' "$scene" "$n" "$threads" "$steps" "$rep" "$rate" >>"$results"
      printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$scene" "$n" "$threads" "$steps" "$code" "$gbskin=$used" "$rep" "$rate" "$cpurate" >>"$skins"
    done
    for lskin in 0.3 "$LMP_SKIN2"; do
      log="$OUT/lmp-$scene-$n-$threads-$lskin-$rep.log"
      cmd=("$LMP" -in "$HERE/bench/lammps/in.bench" -var data "$data" -var dt "$dt" -var steps "$steps"
           -var xhi "$xhi" -var yhi "$yhi" -var xgt "$XGT" -var skin "$lskin" -log none -screen "$log")
      if (( threads > 1 )); then "${MPIRUN[@]}" -np "$threads" "${cmd[@]}" >/dev/null; else "${cmd[@]}" >/dev/null; fi
      loop=$(grep "Loop time" "$log" | tail -1 | awk '{print $4}')
      rate=$(python3 -c "print($n * $steps / $loop)")
      # CPU time of the loop: Loop time x the "% CPU use" LAMMPS prints (per rank, so x ranks for the total)
      cpu=$(grep "CPU use" "$log" | tail -1 | awk '{print $1}' | tr -d '%')
      cpurate=$(python3 -c "print($n * $steps / ($loop * ${cpu:-100} / 100 * $threads))")
      code=lammps; [[ $lskin == 0.3 ]] || code=lammps_skin2
      [[ $code == lammps ]] && printf '%s\t%s\t%s\t%s\tlammps\t%s\t%s\n' "$scene" "$n" "$threads" "$steps" "$rep" "$rate" >>"$results"
      printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$scene" "$n" "$threads" "$steps" "$code" "$lskin" "$rep" "$rate" "$cpurate" >>"$skins"
    done
  done
  echo "bench: $scene n=$n threads=$threads done" >&2
done

python3 - "$skins" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
keys = []
for r in rows:
    k = (r["scene"], int(r["n"]), int(r["threads"]))
    if k not in keys:
        keys.append(k)
codes = ("granbench", "granbench_skin2", "lammps", "lammps_skin2")
def skin_of(k, code):  # the skin asked for and, for granbench, the one used ("auto=0.251")
    return next((r["skin"] for r in rows if (r["scene"], int(r["n"]), int(r["threads"])) == k and r["code"] == code), "")
for column, what in (("particle_steps_per_s", "wall"), ("cpu_particle_steps_per_s", "CPU")):
    print(f"particle-steps per {what} second, medians; gb2, lmp2 = granbench and LAMMPS at their second skins")
    print(f"{'scene':<9} {'N':>8} {'threads':>7} {'gb 0.3':>10} {'gb2':>10} {'LAMMPS 0.3':>10}"
          f" {'lmp2':>10} {'0.3/0.3':>7} {'gb2/lmp2':>8} {'gb.3/lmp2':>9}  skins gb2, lmp2")
    for k in keys:
        med = {}
        for code in codes:
            v = [float(r[column]) for r in rows
                 if (r["scene"], int(r["n"]), int(r["threads"])) == k and r["code"] == code]
            med[code] = statistics.median(v)
        print(f"{k[0]:<9} {k[1]:>8} {k[2]:>7} {med['granbench']:>10.3e} {med['granbench_skin2']:>10.3e}"
              f" {med['lammps']:>10.3e} {med['lammps_skin2']:>10.3e} {med['granbench']/med['lammps']:>7.2f}"
              f" {med['granbench_skin2']/med['lammps_skin2']:>8.2f} {med['granbench']/med['lammps_skin2']:>9.2f}"
              f"  {skin_of(k, 'granbench_skin2')}, {skin_of(k, 'lammps_skin2')}")
PY
# Kept whole or not at all: a run cut short leaves the previous results.tsv in place.
mkdir -p "$BENCH_OUT"
cp "$results" "$BENCH_OUT/results.tsv.tmp-$$"
mv "$BENCH_OUT/results.tsv.tmp-$$" "$BENCH_OUT/results.tsv"
cp "$skins" "$BENCH_OUT/results-skin.tsv.tmp-$$"
mv "$BENCH_OUT/results-skin.tsv.tmp-$$" "$BENCH_OUT/results-skin.tsv"
echo "bench: raw runs in $BENCH_OUT/results.tsv (granbench report SUITE_DIR --bench FILE; found beside the suite" \
  "folders by default)" >&2
