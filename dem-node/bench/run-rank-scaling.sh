#!/usr/bin/env bash
# The DEM over MPI ranks: time per step, CPU per particle-step and the halo's traffic per
# step and rank, 1 against 2 ranks, for settled beds of 48k and 192k pellets in the STREA-1
# cylinder; one table. The numbers behind docs/scaling.md.
#
#   dem-node/bench/run-rank-scaling.sh [BUILD_DIR]      (default: ../../build from here)
#
# Case: the DEM of configs/strea1/base.yaml as it stands (1749 um pellets, 1500 kg/m3, its
# modulus, contact law, DEM step = 1 ms coupling step / dem.substeps, skin 5e-4 m,
# per-particle skins; the log's first line gives dt) in the open
# cylinder of run-vessel-bench.sh (radius 57 mm, the STREA-1 bottom diameter, on a floor):
#   48k   the 47,515-pellet bed of run-vessel-bench.sh's cylinder window (poured at a solids
#         fraction of 0.3 and settled CYL_SETTLE_TIME s; the same recipe and cache, so either
#         script reuses the other's bed), about 22 mm deep;
#   192k  4 copies of it stacked (each lifted by its depth + a diameter: no overlaps; the
#         upper three start falling at 0.3 m/s onto the rough top below) and settled
#         STACK_SETTLE_TIME s: 190,060 pellets, about 90 mm deep. Not a poured bed: the layers
#         keep the packing of the 48k bed (contacts per pellet as in a settled bed); the
#         settling log (in the cache) says how much kinetic energy is left.
# Both beds get their ids renumbered in cell order (4 mm cells, x slowest): a decomposed run
# keeps its particles in id order (dem.neighbor.sort_interval 0), so ids in space order give
# it the memory locality that cell sorting gives one process; every run here uses
# sort_interval 0, one process too, so all do the same work in the same order.
# Each run: WARM untimed coupling steps (1 ms of base.yaml's DEM steps each), then TIMED
# timed ones (the output intervals after the first); 1 rank is one plain process, N ranks
# are mpirun -np N (THREADS OpenMP threads per rank). Columns: ms/step (wall of the timed steps / steps), speed-up against 1 rank of the
# same size, thread count and repeat; CPU us per particle-step (user + system seconds of all
# ranks over all steps, from ranks.csv, / particles / steps: what the machine's load
# disturbs least); ghosts per owned pellet; per step and rank the bytes and messages of the
# ghost refresh, per build and rank the bytes of migration + ghosts + balance, all of it
# per step; halo % = share of the wall in the halo (refresh and redistribution: packing,
# the exchange and the wait for the slower rank); halo cpu % = share of all CPU seconds
# spent there (the rest of the halo's wall is waiting with the CPU given away). load =
# 1-minute load average at the start of each run.
#
# Environment knobs [defaults]:
#   SIZES [48k 192k]  RANKS [1 2]  THREADS [1]  REPEATS [1] (ranks interleaved per repeat)
#   WARM_48k [3] TIMED_48k [6]  WARM_192k [2] TIMED_192k [4]  (coupling steps of 1 ms,
#             TIMED a multiple of WARM; short for the loaded 2-core machine, raise them on a
#             quiet one)
#   SKIN_MODEL [per_particle] (dem.neighbor.skin_model; base.yaml's)
#   CYL_SETTLE_TIME [0.25]  STACK_SETTLE_TIME [0.05] (the drop closes the gaps in ~10 ms,
#             then the stack rings down; each 10 ms costs 1.4e8 particle-steps, so on the
#             loaded machine docs/scaling.md's table used 0.012)
#   CACHE [${XDG_CACHE_HOME:-$HOME/.cache}/wurster/vessel-bench]  (beds, outside git)
#   OUT [dem-node/bench/results]  (git-ignored: rank-scaling-STAMP.csv, work-ranks-STAMP/)
#   MPI_ARGS [--oversubscribe --bind-to none --mca mpi_yield_when_idle 0
#             --mca btl_vader_single_copy_mechanism none]  (dem-node's ranks wait by
#             sleeping: docs/parallel-dem.md, "Waiting ranks"; on a quiet machine with a
#             core per rank, try --bind-to core)
#   BUILD [auto]  (1: cmake --build BUILD_DIR --target dem-node first; auto: when missing)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
build="${1:-$repo/build}"
BUILD="${BUILD:-auto}"
if [[ $BUILD == 1 || ( $BUILD == auto && ! -x "$build/bin/dem-node" ) ]]; then
  echo "== building dem-node in $build" >&2
  cmake --build "$build" --target dem-node >&2
fi
build="$(cd "$build" && pwd)"
dem="$build/bin/dem-node"
[[ -x "$dem" ]] || { echo "no dem-node at $dem" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "/usr/bin/time missing (apt-get install -y time)" >&2; exit 2; }
PY="${PY:-/usr/bin/python3}"
"$PY" -c "import h5py, numpy" 2>/dev/null || { echo "$PY has no h5py/numpy (set PY)" >&2; exit 2; }

SIZES="${SIZES:-48k 192k}"
RANKS="${RANKS:-1 2}"
THREADS="${THREADS:-1}"
REPEATS="${REPEATS:-1}"
SKIN_MODEL="${SKIN_MODEL:-per_particle}"
CYL_SETTLE_TIME="${CYL_SETTLE_TIME:-0.25}"
STACK_SETTLE_TIME="${STACK_SETTLE_TIME:-0.05}"
CACHE="${CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/wurster/vessel-bench}"
OUT="${OUT:-$here/results}"
read -r -a mpi_args <<< "${MPI_ARGS:---oversubscribe --bind-to none --mca mpi_yield_when_idle 0 --mca btl_vader_single_copy_mechanism none}"
[[ "$(id -u)" == 0 ]] && mpi_args+=(--allow-run-as-root)
for r in $RANKS; do
  if (( r > 1 )); then
    command -v mpirun > /dev/null || { echo "mpirun not found (apt-get install -y openmpi-bin)" >&2; exit 2; }
  fi
done

stamp="$(date -u +%Y%m%dT%H%M%SZ)"
work="$OUT/work-ranks-$stamp"
csv="$OUT/rank-scaling-$stamp.csv"
mkdir -p "$work" "$CACHE"
base="$repo/configs/strea1/base.yaml"
R=0.057    # the cylinder's radius (STREA-1 bottom diameter 114 mm), as run-vessel-bench.sh
N=47515    # 200 g of 1749 um pellets at 1500 kg/m3
D=1.749e-3
secs() { awk -v s="$1" 'BEGIN{printf "%.9g", s*1e-3}'; }   # coupling steps -> s
load1() { cut -d' ' -f1 /proc/loadavg; }

# base.yaml's DEM in the open cylinder on a floor; $1 name, $2 end (s), $3 interval (s).
cylinder_yaml() {
  cat <<YAML
# generated by run-rank-scaling.sh
extends: $base
run: {name: $1, end_time: $2, output_interval: $3, coupling_dt: 1.0e-3}
geometry: {vessel: none}
cfd: {fv: {distributor: {enabled: false}, screen: {enabled: false}, nozzle: {model: inlet}}}   # they need a vessel
dem:
  write_state: false
  floor: {enabled: true, z: 0.0}
  cylinder: {enabled: true, radius: $R, center: [0.0, 0.0, 0.0]}
YAML
}

run_settle() {  # dir: settle.yaml there -> particles.h5 + done
  local dir=$1
  OMP_NUM_THREADS=2 OMP_WAIT_POLICY=passive "$dem" --standalone "$dir/settle.yaml" --output "$dir" \
    > "$dir/settle.log" 2>&1 || { echo "settling failed, see $dir/settle.log" >&2; exit 1; }
  date -u > "$dir/done"
}

# The 48k bed: run-vessel-bench.sh's cylinder bed (same recipe, same cache folder).
settle_48k() {
  local dir="$CACHE/cylinder-settle-$CYL_SETTLE_TIME"
  [[ -s "$dir/particles.h5" && -s "$dir/done" ]] && { echo "$dir/particles.h5"; return; }
  mkdir -p "$dir"
  local h
  h=$(awk -v n="$N" -v d="$D" -v r="$R" 'BEGIN{pi=atan2(0,-1); printf "%.6f", n*pi*d^3/6 / (0.3*pi*r*r) + d}')
  { cylinder_yaml cylinder-settle "$CYL_SETTLE_TIME" 0.05
    cat <<YAML
  threads: 2
  insertion:
    model: fill
    seed: 7
    velocity: [0.0, 0.0, -0.3]
    fill: {region: box, target: count, count: $N, box: {lower: [-$R, -$R, 0.0], upper: [$R, $R, $h]}}
YAML
  } > "$dir/settle.yaml"
  echo "== settling the 48k cylinder bed ($CYL_SETTLE_TIME s, 2 threads, not timed) in $dir" >&2
  run_settle "$dir"
  echo "$dir/particles.h5"
}

# bed.py IN OUT COPIES: the last frame of IN, COPIES copies stacked, ids renumbered in cell
# order (4 mm cells, x slowest), one frame in the particles.h5 layout (libs/io
# particle_writer.hpp). Prints the top of the bed (m).
bed_py() {
  "$PY" - "$@" <<'PY'
import sys, h5py, numpy as np
src, dst, k, d = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
with h5py.File(src, "r") as f:
    c = f["frames/count"][-1]; o = f["frames/offset"][-1]
    x = f["particles/position"][o:o + c]; v = f["particles/velocity"][o:o + c]
    dia = f["particles/diameter"][o:o + c]
lift = x[:, 2].max() - x[:, 2].min() + d
x = np.concatenate([x + [0.0, 0.0, m * lift] for m in range(k)])
# The copies above the first start falling at 0.3 m/s (the speed of a 5 mm drop): they
# close the gap of one or two diameters in ~10 ms instead of ~25 ms.
v = np.concatenate([v + [0.0, 0.0, -0.3 if m > 0 else 0.0] for m in range(k)])
dia = np.concatenate([dia] * k)
cell = np.floor((x - x.min(axis=0)) / 4e-3).astype(np.int64)
order = np.lexsort((cell[:, 2], cell[:, 1], cell[:, 0]))
with h5py.File(dst, "w") as g:
    g["frames/time"] = np.array([0.0]); g["frames/step"] = np.array([0], dtype=np.uint64)
    g["frames/offset"] = np.array([0], dtype=np.uint64)
    g["frames/count"] = np.array([len(x)], dtype=np.uint64)
    g["particles/id"] = np.arange(len(x), dtype=np.uint64)
    g["particles/position"] = x[order]; g["particles/velocity"] = v[order]
    g["particles/diameter"] = dia[order]
print(f"{x[:, 2].max() + d:.6f}")
PY
}

bed_for() {  # size -> bed file (cell-ordered ids)
  local size=$1 b48
  b48=$(settle_48k)
  case $size in
    48k)
      local f="$CACHE/rank-scaling-48k-$CYL_SETTLE_TIME.h5"
      [[ -s $f ]] || bed_py "$b48" "$f" 1 "$D" > /dev/null
      echo "$f" ;;
    192k)
      local dir="$CACHE/rank-scaling-stack4-$CYL_SETTLE_TIME-$STACK_SETTLE_TIME"
      local f="$dir/bed.h5"
      if [[ ! -s $f || ! -s $dir/done ]]; then
        mkdir -p "$dir"
        bed_py "$b48" "$dir/stack.h5" 4 "$D" > /dev/null
        { cylinder_yaml stack-settle "$STACK_SETTLE_TIME" "$STACK_SETTLE_TIME"
          cat <<YAML
  threads: 2
  neighbor: {sort_interval: 0}
  insertion: {model: bed_file, bed_file: {path: $dir/stack.h5}}
YAML
        } > "$dir/settle.yaml"
        echo "== settling 4 stacked 48k beds ($STACK_SETTLE_TIME s, 2 threads, not timed) in $dir" >&2
        run_settle "$dir"
        bed_py "$dir/particles.h5" "$f" 1 "$D" > /dev/null
        rm -f "$dir/stack.h5"
      fi
      echo "$f" ;;
    *) echo "unknown size $size (48k 192k)" >&2; exit 2 ;;
  esac
}

echo "== machine: $(nproc) cores, $(uptime)"
echo "== dem-node: $dem (commit $(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo '?')); work files in $work"
echo "size,particles,ranks,threads,repeat,load1,timed_steps,timed_wall_s,ms_per_step,cpu_s,cpu_us_per_particle_step,ghosts_per_owned,step_bytes_per_rank,step_messages_per_rank,build_bytes_per_rank,builds,bytes_per_step_per_rank,halo_share,halo_cpu_share,max_rank_owned,min_rank_owned" > "$csv"
for size in $SIZES; do
  bed=$(bed_for "$size")
  wv="WARM_$size"; tv="TIMED_$size"
  dw=3 dt=6; [[ $size == 192k ]] && dw=2 dt=4
  warm=${!wv:-$dw}; timed=${!tv:-$dt}
  (( timed % warm == 0 )) || { echo "TIMED_$size must be a multiple of WARM_$size" >&2; exit 2; }
  for th in $THREADS; do
    cfg="$work/$size-t$th.yaml"
    { cylinder_yaml "ranks-$size" "$(secs $((warm + timed)))" "$(secs "$warm")"
      cat <<YAML
  threads: $th
  neighbor: {sort_interval: 0, skin_model: $SKIN_MODEL}
  insertion: {model: bed_file, bed_file: {path: $bed}}
YAML
    } > "$cfg"
    for rep in $(seq 1 "$REPEATS"); do
      for np in $RANKS; do
        name="$size-r$np-t$th-$rep"
        log="$work/$name.log" dir="$work/$name"
        l=$(load1)
        cmd=("$dem" --standalone "$cfg" --output "$dir")
        (( np > 1 )) && cmd=(mpirun -np "$np" "${mpi_args[@]}" -x OMP_NUM_THREADS -x OMP_WAIT_POLICY "${cmd[@]}")
        OMP_NUM_THREADS=$th OMP_WAIT_POLICY=passive /usr/bin/time -v -o "$log.time" "${cmd[@]}" > "$log" 2>&1 ||
          { echo "dem-node failed, see $log" >&2; tail -5 "$log" >&2; exit 1; }
        "$PY" - "$log" "$dir/ranks.csv" "$size" "$np" "$th" "$rep" "$l" "$warm" "$timed" >> "$csv" <<'PY'
import csv, re, sys
log, ranks_csv, size, np_, th, rep, load, warm, timed = sys.argv[1:]
warm, timed = int(warm), int(timed)
n, dt, lines = 0, 0.0, []
for line in open(log):
    m = re.search(r"standalone: (\d+) particles, dt (\S+) s", line)
    if m:
        n, dt = int(m.group(1)), float(m.group(2))
    m = re.search(r"\] t = (\S+) s, .* (\S+) particle-steps/s", line)
    if m:
        lines.append((float(m.group(1)), float(m.group(2))))
# The interval lines after the first (untimed): their DEM steps at their rates.
spans = [(round((t - t0) / dt), r) for (t0, _), (t, r) in zip(lines, lines[1:])]
timed = sum(k for k, _ in spans)
wall = sum(k * n / r for k, r in spans)
rows = list(csv.DictReader(open(ranks_csv)))
f = lambda k: [float(r[k]) for r in rows]
steps = f("steps")[0]
cpu = sum(f("cpu_s"))
owned, ghosts = f("owned"), f("ghosts")
builds = max(f("builds"))
per_rank = lambda k: sum(f(k)) / len(rows)
step_b = per_rank("step_bytes") / steps
step_m = per_rank("step_messages") / steps
build_b = per_rank("build_bytes") / max(builds, 1)
all_b = (per_rank("step_bytes") + per_rank("build_bytes")) / steps
halo = per_rank("step_s") + per_rank("build_s")
halo_cpu = sum(f("step_cpu_s")) + sum(f("build_cpu_s"))
loop_wall = max(f("wall_s"))
print(f"{size},{n},{np_},{th},{rep},{load},{timed},{wall:.3f},{1e3 * wall / timed:.3f},{cpu:.2f},"
      f"{1e6 * cpu / (n * steps):.4f},{sum(ghosts) / sum(owned):.4f},{step_b:.0f},{step_m:.2f},"
      f"{build_b:.0f},{builds:.0f},{all_b:.0f},{halo / loop_wall:.4f},{halo_cpu / cpu:.4f},"
      f"{max(owned):.0f},{min(owned):.0f}")
PY
        rm -rf "$dir/particles.h5" "$dir/particles.xdmf.h5"
        tail -1 "$csv"
      done
    done
  done
done

echo
echo "== load: 1-minute average at the start of each run; speed-up: 1-rank ms/step of the same size, threads and repeat / this"
"$PY" - "$csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
one = {(r["size"], r["threads"], r["repeat"]): float(r["ms_per_step"]) for r in rows if r["ranks"] == "1"}
hdr = ("size", "pellets", "ranks", "thr", "rep", "load", "ms/step", "speed-up", "cpu us/p-step",
       "ghosts/own", "step B/rank", "msgs/step", "build kB/rank", "builds", "B/step/rank", "halo %",
       "halo cpu %")
print("| " + " | ".join(hdr) + " |")
print("|" + "---|" * len(hdr))
for r in rows:
    k = (r["size"], r["threads"], r["repeat"])
    sp = f"{one[k] / float(r['ms_per_step']):.2f}" if k in one else "-"
    print("| " + " | ".join([r["size"], r["particles"], r["ranks"], r["threads"], r["repeat"], r["load1"],
          f"{float(r['ms_per_step']):.1f}", sp, f"{float(r['cpu_us_per_particle_step']):.3f}",
          f"{float(r['ghosts_per_owned']):.3f}", r["step_bytes_per_rank"], r["step_messages_per_rank"],
          f"{float(r['build_bytes_per_rank']) / 1e3:.0f}", r["builds"], r["bytes_per_step_per_rank"],
          f"{100 * float(r['halo_share']):.1f}", f"{100 * float(r['halo_cpu_share']):.1f}"]) + " |")
PY
echo "== rows: $csv"
