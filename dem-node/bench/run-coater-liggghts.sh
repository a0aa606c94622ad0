#!/usr/bin/env bash
# DEM in the coater: Wurster dem-node (standalone) vs LIGGGHTS 3.8, the 200 g STREA-1 bed in
# the STREA-1 vessel (issue 14, point 3), both codes in the same run.
#
#   dem-node/bench/run-coater-liggghts.sh [BUILD_DIR]     (default: ../../build from here)
#
# Needs: dem-node and wurster in BUILD_DIR/bin (cmake --build BUILD_DIR --target dem-node
# wurster), LIGGGHTS 3.8 and Open MPI (Debian: apt-get install -y liggghts openmpi-bin; a
# benchmark-only dependency, not in scripts/install-deps.sh), /usr/bin/time, and a python
# with h5py and numpy (PY, default /usr/bin/python3).
#
# The case: configs/strea1/base.yaml's pellets and contact law, DEM only (no gas): 200 g
# (47,515) pellets of ~1.75 mm, 1500 kg/m3, E 1e7 Pa, nu 0.3, restitution 0.85 pellet-pellet
# / 0.6 pellet-wall, sliding friction 0.38 / 0.6, rolling friction 0.45 (cdt, constant
# directional torque: LIGGGHTS' rolling_friction cdt), Hertz + history + Tsuji damping,
# dt 1e-5 s, gravity 9.81 m/s2, in the STREA-1 vessel (run 2: H_t 150 mm, H_p 15 mm; cone,
# bowl distributor, Wurster tube, closed top). Walls of the pellet material (elastic, E 1e7,
# nu 0.3) in both codes (the base case's dem.wall is rigid, which LIGGGHTS can only
# approach with a very stiff wall; docs/dem-backends.md).
#  - dem-node: its exact analytic walls (geometry.vessel: strea1).
#  - LIGGGHTS: `fix mesh/surface` of the STL files `wurster geometry export` writes from the
#    same analytic surfaces (one per wall part; within STL_TOL of them), all in one
#    `fix wall/gran ... mesh`.
# Two windows, each WARM untimed then TIMED timed steps, both codes from the same state:
#  settled  the settled bed (last frame of BED: positions, velocities; no spin or springs,
#           as LIGGGHTS' read_data gives). BED defaults to the cached settle run
#           CACHE/settle-200g-t0.6/particles.h5, made when missing by
#           `dem-node --standalone configs/strea1/settle-200g.yaml` (0.6 s of pouring and
#           settling: tens of minutes on 2 cores; not timed).
#  pour     the pour into the vessel: dem-node's fill insertion (seed POUR_SEED) of the
#           200 g between z = POUR_ZMIN and POUR_ZMAX, all falling at POUR_SPEED, poured for
#           POUR_PRE s by dem-node (not timed; cached), so that the lower part has landed
#           and the rest is raining onto it and onto the bowl and cone: both codes start
#           from that frame (wall-heavy, agitated).
# dem-node: dem.threads = OMP_NUM_THREADS = cores, OMP_WAIT_POLICY=passive, skin WURSTER_SKIN
#   (base.yaml's 5e-4 m), dem.neighbor.sort_interval 20; rate = N x TIMED / wall time of the
#   output intervals after the first.
# LIGGGHTS: the commands `liggghts_input` (BUILD_DIR/bin) writes from the dem-node config
#   below, the LIGGGHTS backend's mapping (docs/dem-backends.md: the restitution handed over
#   is the one that gives LIGGGHTS our calibrated damping), with `processors * * 1`, then
#   liggghts/coater-run.in (the measured runs), `mpirun -np 1|2 --bind-to none --mca mpi_yield_when_idle 1`,
#   `neigh_modify delay 0` (a list check every step, rebuilt only when a pellet moved half the
#   skin), atom sorting at its default (every 1000 steps, spatial bins); skins SKINS and mesh
#   max edges MESH_EDGES scanned on the first window on 1 core, best kept; rate = N x TIMED /
#   "Loop time" of the timed run.
# Physics check after each window (both codes' final positions, same analysis): centre of
#   mass height, bed top (98th percentile of z + r), mean speed, pellets in the tube, and
#   contacts per pellet as each code counts them.
# Memory: peak RSS (/usr/bin/time -v; for mpirun -np 2 the largest rank) / N.
# CPU: user + system seconds of the whole process (all threads / ranks) and particle-steps
#   per CPU second over it (start-up and untimed steps included; a column "ratio_cpu"):
#   on a loaded machine the wall-time rates follow the scheduler more than the code.
#
# Environment knobs (defaults in brackets):
#   WINDOWS [settled pour]  CORES [1 2]  REPEATS [2] (interleaved; best kept)
#   WARM [1000] TIMED [2000]                 steps; multiples of 100, TIMED of WARM
#   BED [CACHE/settle-200g-tSETTLE_TIME/particles.h5]  settled bed (a particles.h5; last frame)
#   SETTLE_TIME [0.6]    end time of the settle run made when BED is missing (the preset's)
#   CACHE [${XDG_CACHE_HOME:-~/.cache}/wurster/coater-liggghts]   beds, outside git
#   POUR_ZMIN [0.003] POUR_ZMAX [0.108] POUR_SPEED [1.0] POUR_SEED [2015] POUR_PRE [0.05]
#   STL_TOL [2e-6]       chordal tolerance of the exported meshes, m. The mesh lies inside
#                        the curved walls by up to this much, and the bed's wall overlaps
#                        are ~1e-4 m: with 2e-5 m LIGGGHTS' bed (settled against the exact
#                        walls) was squeezed and its mean speed after 600 steps 20 % above
#                        dem-node's; with 2e-6 m the two agree to ~1 % (README)
#   MESH_EDGES [4e-2 2e-2]  LIGGGHTS meshes tried (--max-edge, m); LIGGGHTS_MESH_EDGE set:
#                        use it, skip the scan. At STL_TOL 2e-6, single tries on the settled
#                        window (1 core, loaded machine, CPU s of 600 steps): 8 cm 21.3 s,
#                        4 cm 11.6 s, 2 cm 13.3 s; 0 (one row of triangles per wall part)
#                        aborts LIGGGHTS: 230 mm long slivers on the cone
#   SKINS [5e-4 1e-3 2e-3]  LIGGGHTS_SKIN set: use it, skip the scan
#   WURSTER_SKIN [5e-4]  OUT [dem-node/bench/results]  PY [/usr/bin/python3]
# Output: OUT/coater_liggghts-STAMP.csv (every run), ...-summary.csv, OUT/work-STAMP/ (inputs,
# logs, the physics table).
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
# shellcheck source=liggghts-common.sh
source "$here/liggghts-common.sh"
lg_setup "${1:-$here/../../build}" wurster
wurster="$build/bin/wurster"
lig_input="$build/bin/liggghts_input"
[[ -x "$lig_input" ]] || { echo "no liggghts_input in $build/bin (cmake --build $build --target liggghts_input)" >&2; exit 2; }

WINDOWS="${WINDOWS:-settled pour}"
CORES="${CORES:-1 2}"
REPEATS="${REPEATS:-2}"
WARM="${WARM:-1000}"
TIMED="${TIMED:-2000}"
CACHE="${CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/wurster/coater-liggghts}"
SETTLE_TIME="${SETTLE_TIME:-0.6}"
BED="${BED:-$CACHE/settle-200g-t$SETTLE_TIME/particles.h5}"
POUR_ZMIN="${POUR_ZMIN:-0.003}"
POUR_ZMAX="${POUR_ZMAX:-0.108}"
POUR_SPEED="${POUR_SPEED:-1.0}"
POUR_SEED="${POUR_SEED:-2015}"
POUR_PRE="${POUR_PRE:-0.05}"
STL_TOL="${STL_TOL:-2e-6}"
MESH_EDGES="${MESH_EDGES:-4e-2 2e-2}"
SKINS="${SKINS:-5e-4 1e-3 2e-3}"
WURSTER_SKIN="${WURSTER_SKIN:-5e-4}"
OUT="${OUT:-$here/results}"
PY="${PY:-/usr/bin/python3}"
(( WARM % 100 == 0 && TIMED % WARM == 0 )) || { echo "WARM must be a multiple of 100 and TIMED of WARM" >&2; exit 2; }
"$PY" -c "import h5py, numpy" 2>/dev/null || { echo "$PY has no h5py/numpy (set PY)" >&2; exit 2; }
for w in $WINDOWS; do [[ $w == settled || $w == pour ]] || { echo "unknown window '$w' (WINDOWS: settled pour)" >&2; exit 2; }; done

lg_workdir "$OUT" coater_liggghts
mkdir -p "$CACHE"
echo "window,code,particles,cores,repeat,skin_m,mesh_edge_m,warm_steps,timed_steps,timed_wall_s,particle_steps_per_s,contacts_pp,peak_rss_kB,rss_per_particle_B,load1,cpu_s_whole_run,particle_steps_per_cpu_s_whole_run" > "$csv"
phys="$work/physics.txt"

# The dem-node keys of the case (configs/strea1/base.yaml's dem.* without the gas); the
# insertion and the run block are added per use.
case_yaml() {
  local name=$1 end=$2 interval=$3 threads=$4
  cat <<YAML
# coater benchmark ($name), generated by dem-node/bench/run-coater-liggghts.sh
gravity: [0.0, 0.0, -9.81]
run: {name: $name, end_time: $end, coupling_dt: 1.0e-3, output_interval: $interval}
grid: {lower: [-0.125, -0.125, 0.0], upper: [0.125, 0.125, 0.4]}
geometry:
  vessel: strea1
  strea1: {h_t: 0.150, h_p: 0.015}
dem:
  substeps: 100
  threads: $threads
  max_impact_speed: 2.0
  neighbor: {skin: $WURSTER_SKIN, sort_interval: 20}
  particle: {diameter: 1.749e-3, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  wall: {model: elastic, elastic: {youngs_modulus: 1.0e7, poisson_ratio: 0.3}}
  write_state: false
  contact:
    normal: hertz
    damping: tsuji
    tangential: history
    rolling: cdt
    particle_particle: {restitution: 0.85, friction: 0.38, rolling_friction: 0.45}
    particle_wall: {restitution: 0.6, friction: 0.6, rolling_friction: 0.45}
YAML
}

echo "== machine: $(nproc) cores, $(uptime)"
echo "== dem-node: $dem (commit $(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo '?'))"
echo "== liggghts: $liggghts, mpirun: ${mpirun_cmd[*]:-none}"
echo "== windows: $WINDOWS; cores: $CORES; repeats: $REPEATS; warm $WARM + timed $TIMED steps of 1e-5 s; work files in $work"

# ---- the two starting states (cached outside git) ------------------------------------------
if [[ " $WINDOWS " == *" settled "* && ! -s "$BED" ]]; then
  echo "== no settled bed at $BED: pouring and settling it for $SETTLE_TIME s (configs/strea1/settle-200g.yaml, dem-node, 2 threads, not timed; at 0.6 s tens of minutes)"
  s0=$SECONDS
  sdir="$(dirname "$BED")"
  sed "s/^  end_time: .*/  end_time: $SETTLE_TIME/" "$repo/configs/strea1/settle-200g.yaml" > "$work/settle-200g.yaml"
  OMP_NUM_THREADS=2 OMP_WAIT_POLICY=passive "$dem" --standalone "$work/settle-200g.yaml" \
    --output "$sdir.part" > "$work/settle-200g.log" 2>&1 ||
    { echo "settling failed, see $work/settle-200g.log" >&2; tail -5 "$work/settle-200g.log" >&2; exit 1; }
  rm -rf "$sdir" && mv "$sdir.part" "$sdir"
  echo "   (settling took $((SECONDS - s0)) s)"
fi
pour_bed="$CACHE/pour-z$POUR_ZMIN-$POUR_ZMAX-v$POUR_SPEED-s$POUR_SEED-t$POUR_PRE/particles.h5"
if [[ " $WINDOWS " == *" pour "* && ! -s "$pour_bed" ]]; then
  echo "== the pour's start: dem-node fill insertion, then $POUR_PRE s of pouring (2 threads, not timed)"
  d="$(dirname "$pour_bed")"
  { case_yaml coater-pour-start "$POUR_PRE" "$POUR_PRE" 2
    cat <<YAML
  insertion:
    model: fill
    seed: $POUR_SEED
    fill:
      region: vessel
      vessel: {z_min: $POUR_ZMIN, z_max: $POUR_ZMAX}
      target: mass
      mass: 0.200
    size: {model: monodisperse}
    velocity: [0.0, 0.0, -$POUR_SPEED]
YAML
  } > "$work/pour-start.yaml"
  s0=$SECONDS
  OMP_NUM_THREADS=2 OMP_WAIT_POLICY=passive "$dem" --standalone "$work/pour-start.yaml" --output "$d.part" \
    > "$work/pour-start.log" 2>&1 || { echo "pour start failed, see $work/pour-start.log" >&2; tail -5 "$work/pour-start.log" >&2; exit 1; }
  rm -rf "$d" && mv "$d.part" "$d"
  echo "   (took $((SECONDS - s0)) s)"
fi

# A window's start: LIGGGHTS data file (Atoms, Velocities; spin 0) from the last frame.
start_of() { case "$1" in settled) echo "$BED";; pour) echo "$pour_bed";; esac; }
for win in $WINDOWS; do
  "$PY" - "$(start_of "$win")" "$work/$win.data" <<'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
c = int(f["frames/count"][-1]); o = int(f["frames/offset"][-1])
x = f["particles/position"][o:o + c]; v = f["particles/velocity"][o:o + c]; d = f["particles/diameter"][o:o + c]
with open(sys.argv[2], "w") as out:
    out.write(f"STREA-1 coater bed, t = {f['frames/time'][-1]:.4f} s of {sys.argv[1]}\n\n{c} atoms\n2 atom types\n\n")
    out.write("-0.127 0.127 xlo xhi\n-0.127 0.127 ylo yhi\n-0.002 0.402 zlo zhi\n\nAtoms\n\n")
    for k in range(c):
        out.write(f"{k + 1} 1 {d[k]:.9g} 1500 {x[k,0]:.12g} {x[k,1]:.12g} {x[k,2]:.12g}\n")
    out.write("\nVelocities\n\n")
    for k in range(c):
        out.write(f"{k + 1} {v[k,0]:.12g} {v[k,1]:.12g} {v[k,2]:.12g} 0 0 0\n")
print(f"   {sys.argv[1]}: {c} pellets, t = {f['frames/time'][-1]:.4f} s, top centre at "
      f"{x[:, 2].max()*1e3:.1f} mm, max speed {np.max(np.linalg.norm(v, axis=1)):.3g} m/s")
PY
  { case_yaml "coater-$win" "$(awk -v s="$((WARM + TIMED))" 'BEGIN{printf "%.9g", s*1e-5}')" \
      "$(awk -v s="$WARM" 'BEGIN{printf "%.9g", s*1e-5}')" THREADS
    echo "  insertion: {model: bed_file, bed_file: {path: $(start_of "$win")}}"
  } > "$work/coater-$win.yaml"
done

# ---- the vessel as STL, per LIGGGHTS mesh resolution ----------------------------------------
stl_dir() { echo "$work/stl-e$1"; }
sed "s/threads: THREADS/threads: 1/" "$work/coater-${WINDOWS%% *}.yaml" > "$work/export.yaml"
for e in ${LIGGGHTS_MESH_EDGE:-$MESH_EDGES}; do
  "$wurster" geometry export "$work/export.yaml" --output "$(stl_dir "$e")" \
    --tolerance "$STL_TOL" --max-edge "$e" | tail -1 | sed 's/^/   /'
done

# Final positions of a run -> one physics line (the same analysis for both codes).
physics() {
  "$PY" - "$@" <<'PY'
import sys, h5py, numpy as np
label, kind, path, contacts = sys.argv[1:5]
if kind == "h5":
    f = h5py.File(path, "r"); c = int(f["frames/count"][-1]); o = int(f["frames/offset"][-1])
    x = f["particles/position"][o:o + c]; v = f["particles/velocity"][o:o + c]
else:   # LIGGGHTS write_dump: id x y z vx vy vz after the ITEM: ATOMS line
    lines = open(path).read().splitlines()
    k = next(i for i, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    a = np.loadtxt(lines[k + 1:]); a = a[np.argsort(a[:, 0])]
    x = a[:, 1:4]; v = a[:, 4:7]
r = np.hypot(x[:, 0], x[:, 1]); z = x[:, 2]
tube = np.sum((r < 0.024) & (z > 0.015) & (z < 0.165))
top = np.sort(z)[int(0.98 * len(z))] + 0.8745e-3
print(f"{label:<34} {len(z):>6} {np.mean(z)*1e3:>9.3f} {top*1e3:>8.2f} {np.mean(np.linalg.norm(v, axis=1)):>10.4f} "
      f"{tube:>7} {float(contacts):>8.3f}")
PY
}
printf "%-34s %6s %9s %8s %10s %7s %8s\n" "window / code / cores / repeat" N "com_z mm" "top mm" "mean |v|" "in tube" "contacts" > "$phys"

# run_wurster WINDOW CORES REP -> a CSV row
run_wurster() {
  local win=$1 cores=$2 rep=$3
  local stem="$work/coater-$win"
  local cfg="$stem-t$cores.yaml" log="$stem-wurster-c$cores-r$rep.log" dir="$stem-wurster-c$cores-r$rep"
  sed "s/threads: THREADS/threads: $cores/" "$stem.yaml" > "$cfg"
  local l=$(load1)
  OMP_NUM_THREADS=$cores OMP_WAIT_POLICY=passive /usr/bin/time -v -o "$log.time" \
    "$dem" --standalone "$cfg" --output "$dir" > "$log" 2>&1 ||
    { echo "dem-node failed, see $log" >&2; tail -5 "$log" >&2; exit 1; }
  local np
  np=$("$PY" -c "import h5py; print(int(h5py.File('$dir/particles.h5','r')['frames/count'][-1]))")
  # The interval lines after the first (untimed) one are the timed window.
  local row wall last_c
  read -r wall last_c < <(dem_window "$log" "$np" "$WARM")
  row=$(awk -v win="$win" -v n="$np" -v warm="$WARM" -v timed="$TIMED" -v rss="$(rss_of "$log.time")" -v l="$l" \
      -v cores="$cores" -v rep="$rep" -v skin="$WURSTER_SKIN" -v wall="$wall" -v last_c="$last_c" '
    BEGIN { printf "%s,wurster,%d,%d,%d,%s,analytic,%d,%d,%.3f,%.0f,%.3f,%d,%.0f,%s\n", win, n, cores, rep, skin,
      warm, timed, wall, n*timed/wall, last_c/n, rss, rss*1024/n, l }')
  row="$row,$(cpu_cols "$log.time" "$np" "$((WARM + TIMED))")"
  echo "$row" >> "$csv"
  physics "$win wurster c$cores r$rep" h5 "$dir/particles.h5" "$(cut -d, -f12 <<<"$row")" >> "$phys"
  rm -rf "$dir"
  echo "$row"
}

# run_liggghts WINDOW CORES REP SKIN EDGE -> a CSV row
run_liggghts() {
  local win=$1 cores=$2 rep=$3 skin=$4 e=$5
  local log="$work/coater-$win-liggghts-c$cores-s$skin-e$e-r$rep.log" final="$work/final-$win-c$cores-r$rep.dump"
  local l=$(load1)
  liggghts_cmd "$cores"
  # The case from the dem-node config (the backend's mapping), slabs in x-y, the runs.
  local input="$work/coater-$win-s$skin-e$e.in"
  { "$lig_input" "$work/export.yaml" "$win.data" "$(stl_dir "$e")" --set "dem.neighbor.skin=$skin" |
      awk '{ print } /^units si$/ { print "processors * * 1" }'
    cat "$here/liggghts/coater-run.in"; } > "$input" ||
    { echo "liggghts_input failed for $input" >&2; exit 1; }
  (cd "$work" && OMP_NUM_THREADS=1 /usr/bin/time -v -o "$log.time" "${LG_CMD[@]}" -in "$input" \
     -log none -nocite -var warm "$WARM" -var timed "$TIMED" -var final "$final" > "$log" 2>&1) ||
    { echo "LIGGGHTS failed, see $log" >&2; tail -5 "$log" >&2; exit 1; }
  local row t steps atoms c
  read -r t steps atoms c < <(liggghts_loop "$log")
  row=$(awk -v win="$win" -v rss="$(rss_of "$log.time")" -v l="$l" -v cores="$cores" -v rep="$rep" -v skin="$skin" \
      -v e="$e" -v warm="$WARM" -v timed="$TIMED" -v t="$t" -v steps="$steps" -v atoms="$atoms" -v c="$c" '
    BEGIN { printf "%s,liggghts,%d,%d,%d,%s,%s,%d,%d,%.3f,%.0f,%.3f,%d,%.0f,%s\n", win, atoms, cores, rep, skin, e,
      warm, timed, t, atoms*steps/t, c/atoms, rss, rss*1024/atoms, l }')
  row="$row,$(cpu_cols "$log.time" "$(cut -d, -f3 <<<"$row")" "$((WARM + TIMED))")"
  echo "$row" >> "$csv"
  physics "$win liggghts c$cores r$rep" dump "$final" "$(cut -d, -f12 <<<"$row")" >> "$phys"
  rm -f "$final"
  echo "$row"
}

best_skin="${LIGGGHTS_SKIN:-}" best_edge="${LIGGGHTS_MESH_EDGE:-}"
first="${WINDOWS%% *}"
if [[ -z $best_skin || -z $best_edge ]]; then
  skins="${LIGGGHTS_SKIN:-$SKINS}" edges="${LIGGGHTS_MESH_EDGE:-$MESH_EDGES}"
  echo "== LIGGGHTS scan ($first window, 1 core): skins $skins, mesh max edges $edges"
  best_rate=0
  for s in $skins; do
    for e in $edges; do
      row=$(run_liggghts "$first" 1 0 "$s" "$e")
      echo "$row"
      r=$(cut -d, -f11 <<<"$row")
      if (( r > best_rate )); then best_rate=$r; best_skin=$s; best_edge=$e; fi
    done
  done
  echo "== LIGGGHTS chosen: skin $best_skin m, mesh max edge $best_edge m"
fi

for win in $WINDOWS; do
  for cores in $CORES; do
    for rep in $(seq 1 "$REPEATS"); do   # interleaved, so both codes see the same load
      run_wurster "$win" "$cores" "$rep"
      run_liggghts "$win" "$cores" "$rep" "$best_skin" "$best_edge"
    done
  done
done
rm -f "$work"/*.data

echo
echo "== physics after each window (same analysis of both codes' final positions; contacts as each code counts them):"
cat "$phys"
echo
echo "== $(uptime)"
"$PY" - "$csv" "$best_skin" "$best_edge" <<'PY'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if r["repeat"] != "0" and
        (r["code"] == "wurster" or (r["skin_m"] == sys.argv[2] and r["mesh_edge_m"] == sys.argv[3]))]
best = {}
for r in rows:
    k = (r["window"], r["code"], int(r["cores"]))
    if k not in best or float(r["particle_steps_per_s"]) > float(best[k]["particle_steps_per_s"]):
        best[k] = r
out = sys.argv[1].replace(".csv", "-summary.csv")
with open(out, "w") as f:
    f.write("window,particles,cores,wurster_psps,liggghts_psps,ratio,wurster_rss_B_per_particle,liggghts_rss_B_per_particle,wurster_contacts_pp,liggghts_contacts_pp,load1_wurster,load1_liggghts,wurster_psps_per_cpu_s,liggghts_psps_per_cpu_s,ratio_cpu\n")
    print(f"{'window':>8} {'N':>6} {'cores':>5} {'wurster p-s/s':>14} {'liggghts p-s/s':>15} {'ratio':>6} {'W B/part':>9} {'L B/part':>9} {'W cont/p':>8} {'L cont/p':>8} {'load':>11} {'W p-s/cpu-s':>12} {'L p-s/cpu-s':>12} {'ratio':>6}")
    for w in dict.fromkeys(k[0] for k in best):
        for c in sorted({k[2] for k in best if k[0] == w}):
            a, b = best.get((w, "wurster", c)), best.get((w, "liggghts", c))
            if not a or not b:
                continue
            ra, rb = float(a["particle_steps_per_s"]), float(b["particle_steps_per_s"])
            # CPU rates: best of the repeats, each code on its own (whole runs).
            ca, cb = (max(float(r["particle_steps_per_cpu_s_whole_run"]) for r in rows
                          if r["window"] == w and r["code"] == code and int(r["cores"]) == c)
                      for code in ("wurster", "liggghts"))
            print(f"{w:>8} {a['particles']:>6} {c:>5} {ra:>14.3e} {rb:>15.3e} {ra/rb:>6.2f} {float(a['rss_per_particle_B']):>9.0f} "
                  f"{float(b['rss_per_particle_B']):>9.0f} {a['contacts_pp']:>8} {b['contacts_pp']:>8} {a['load1']:>5}/{b['load1']:<5} "
                  f"{ca:>12.3e} {cb:>12.3e} {ca/cb:>6.2f}")
            f.write(f"{w},{a['particles']},{c},{ra:.0f},{rb:.0f},{ra/rb:.3f},{a['rss_per_particle_B']},{b['rss_per_particle_B']},"
                    f"{a['contacts_pp']},{b['contacts_pp']},{a['load1']},{b['load1']},{ca:.0f},{cb:.0f},{ca/cb:.3f}\n")
print(f"LIGGGHTS: skin {sys.argv[2]} m, mesh max edge {sys.argv[3]} m; rows: {sys.argv[1]}; summary: {out}")
PY
