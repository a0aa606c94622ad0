#!/usr/bin/env bash
# DEM benchmark: Wurster dem-node (standalone) vs LIGGGHTS 3.8, same cases, same run.
#
#   dem-node/bench/run_liggghts_comparison.sh [BUILD_DIR]     (default: ../../build from here)
#
# CASES [cylinder]: any of
#  cylinder  the issue-3 case: N spheres of 1.75 mm, 1500 kg/m3, E 5e6 Pa, nu 0.3, e 0.6,
#            mu 0.3 (Hertz + history, no rolling friction; walls of the same material) in a
#            vertical cylinder of the STREA-1 bottom diameter (114 mm) on a floor. dem-node
#            pours them (random placement at a solids fraction of 0.3, falling) and settles
#            them (not timed, 2 threads); both codes then start from the same settled
#            positions and velocities (the last particles.h5 frame; a read_data file with
#            Atoms and Velocities for LIGGGHTS) and run two windows, each WARM untimed
#            steps then TIMED timed steps: "dense" (fixed floor) and "agitated" (the floor
#            vibrates, z = A sin(2 pi f t), A = AMP, f = FREQ: Gamma = A (2 pi f)^2 / g = 3
#            by default, so the bed is thrown up once per period). LIGGGHTS: zcylinder and
#            zplane primitives (dense), the floor as a 2-triangle mesh under move/mesh
#            wiggle (agitated; its primitive walls cannot move along their normal).
#  lattice   the older jammed-lattice box (E 1e7, e 0.85/0.6, mu 0.38/0.6, rolling cdt
#            0.45; SETTLE untimed then TIMED timed steps): a simple-cubic lattice of 1.75 mm
#            pellets at spacing = diameter, 25 layers, in a box of four side walls and a
#            floor with 10 nm of clearance, gravity tilted by 4.1 degrees toward the +x+y
#            corner so the block jams laterally (about 3 contacts per particle).
# dt = 1e-5 s throughout.
# Environment knobs (defaults in brackets):
#   SIZES [12k 48k]  cylinder: 12k/48k/192k = 12,000/48,000/192,000 pellets;
#                    lattice: 22x22x25 = 12,100, 44x44x25 = 48,400, 88x88x25 = 193,600
#   CORES [1 2]      (dem.threads + OMP_NUM_THREADS for dem-node, mpirun -np for LIGGGHTS)
#   REPEATS [2]      (best of REPEATS is reported)
#   WARM [1000] TIMED [2000]     cylinder windows (steps; multiples of 100, TIMED of WARM)
#   AMP [3.0e-4] FREQ [50]       vibrating floor (m, Hz)
#   WARM_<size> TIMED_<size>     per-size windows [WARM_192k 500, TIMED_192k 1000]
#   WINDOWS_<size>               cylinder windows of a size [dense agitated; WINDOWS_192k dense]
#   SETTLE_TIME [auto]           cylinder settling time, s (auto: 2 sqrt(2 H / g) + 0.05 s
#                                for the poured height H: 0.15 s at 12k, 0.24 s at 48k)
#   STACK_SIZES [192k]           cylinder sizes built as STACK_COPIES = N/48000 copies of
#                                the settled 48k bed stacked, then settled
#                                STACK_SETTLE_TIME [0.2] s, instead of poured
#   SETTLE [1000]                lattice: untimed steps (TIMED must be a multiple of it)
#   SKINS [1e-4 2.5e-4 5e-4]   (LIGGGHTS skins tried at the first size, 1 core, on the
#                               first case's first window; best kept)
#   LIGGGHTS_SKIN [unset]      (set: use this skin, skip the scan)
#   WURSTER_SKIN [2.5e-4]      (dem.neighbor.skin, dem-node's default)
#   OUT [dem-node/bench/results]
# Output: OUT/liggghts_comparison-STAMP.csv (every run), ...-summary.csv (best of repeats,
# ratio, memory) and OUT/work-STAMP/ (generated inputs and the logs of both codes).
# Peak RSS comes from /usr/bin/time -v; for mpirun -np 2 it is the largest rank.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=liggghts-common.sh
source "$here/liggghts-common.sh"
lg_setup "${1:-$here/../../build}"

CASES="${CASES:-cylinder}"
SIZES="${SIZES:-12k 48k}"
CORES="${CORES:-1 2}"
REPEATS="${REPEATS:-2}"
SETTLE="${SETTLE:-1000}"
WARM="${WARM:-1000}"
TIMED="${TIMED:-2000}"
AMP="${AMP:-3.0e-4}"
FREQ="${FREQ:-50}"
SETTLE_TIME="${SETTLE_TIME:-}"
STACK_SIZES="${STACK_SIZES:-192k}"
# Windows of a size (WARM_<size>, TIMED_<size>; the others use WARM and TIMED): the 192k
# windows are half as long (0.5 + 1 x 10^3 steps, still 1.9e8 timed particle-steps).
WARM_192k="${WARM_192k:-500}"
TIMED_192k="${TIMED_192k:-1000}"
# Cylinder windows of a size (WINDOWS_<size>, default "dense agitated"): at 192k the dense
# one only (the agitated window is one floor period, 2000 steps, at the other sizes).
WINDOWS_192k="${WINDOWS_192k:-dense}"
STACK_SETTLE_TIME="${STACK_SETTLE_TIME:-0.2}"
SKINS="${SKINS:-1e-4 2.5e-4 5e-4}"
WURSTER_SKIN="${WURSTER_SKIN:-2.5e-4}"
OUT="${OUT:-$here/results}"
PY="${PY:-/usr/bin/python3}"   # with h5py (the bed is read from dem-node's particles.h5)
for c in $CASES; do
  case "$c" in
    lattice) (( TIMED % SETTLE == 0 )) || { echo "TIMED must be a multiple of SETTLE" >&2; exit 2; } ;;
    cylinder) (( WARM % 100 == 0 && TIMED % WARM == 0 )) || { echo "WARM must be a multiple of 100 and TIMED of WARM" >&2; exit 2; }
              "$PY" -c "import h5py" 2>/dev/null || { echo "$PY has no h5py (set PY)" >&2; exit 2; } ;;
    *) echo "unknown case '$c' (CASES: cylinder lattice)" >&2; exit 2 ;;
  esac
done

lg_workdir "$OUT" liggghts_comparison
echo "case,code,particles,cores,repeat,skin_m,settle_steps,timed_steps,timed_wall_s,particle_steps_per_s,contacts_pp,peak_rss_kB,rss_per_particle_B,load1,cpu_s_whole_run,particle_steps_per_cpu_s_whole_run" > "$csv"

d=1.75e-3; a=1.75e-3; nz=25; gap=1e-8
gx=0.5; gy=0.5; gz=-9.784487   # |g| = 9.81 m/s2, tilted 4.1 deg
nxy_of() { case "$1" in 12k) echo 22;; 48k) echo 44;; 192k) echo 88;; *) echo "$1";; esac; }

# Geometry for a size: origin of the lattice, wall half-width, domain.
geom() {
  local n=$1
  awk -v n="$n" -v a="$a" -v d="$d" -v nz="$nz" -v gap="$gap" 'BEGIN{
    o = -(n-1)/2*a; W = (n-1)/2*a + d/2 + gap; oz = d/2 + gap; top = oz + (nz-1)*a + d;
    printf "%.9g %.9g %.9g %.9g\n", o, W, oz, top }'
}

write_cases() {
  local n=$1 tag=$2
  read -r o W oz top < <(geom "$n")
  local dom=$(awk -v W="$W" 'BEGIN{printf "%.9g", W + 2e-3}')
  local ztop=$(awk -v t="$top" 'BEGIN{printf "%.9g", t + 5e-3}')
  # LIGGGHTS data file: id type diameter density x y z, same order as dem-node's lattice.
  awk -v n="$n" -v nz="$nz" -v a="$a" -v d="$d" -v o="$o" -v oz="$oz" -v dom="$dom" -v ztop="$ztop" 'BEGIN{
    printf "dense-box lattice\n\n%d atoms\n2 atom types\n\n", n*n*nz;
    printf "%.9g %.9g xlo xhi\n%.9g %.9g ylo yhi\n%.9g %.9g zlo zhi\n\nAtoms\n\n", -dom, dom, -dom, dom, -1e-3, ztop;
    id = 0;
    for (k = 0; k < nz; k++) for (j = 0; j < n; j++) for (i = 0; i < n; i++)
      printf "%d 1 %.9g 1500 %.12g %.12g %.12g\n", ++id, d, o + i*a, o + j*a, oz + k*a;
  }' > "$work/lattice-$tag.data"
  echo "$W" > "$work/W-$tag"
  # dem-node config: coupling_dt 1e-3 s x 100 substeps = dt 1e-5 s; one output frame at
  # the end of the settling and one at the end of the timed window.
  local cdt=1.0e-3 sub=100
  local end=$(awk -v s="$SETTLE" -v t="$TIMED" 'BEGIN{printf "%.9g", (s+t)*1e-5}')
  local interval=$(awk -v s="$SETTLE" 'BEGIN{printf "%.9g", s*1e-5}')
  cat > "$work/dense-box-$tag.yaml" <<YAML
# dense-box benchmark, generated by run_liggghts_comparison.sh ($tag: $((n*n*nz)) pellets)
gravity: [$gx, $gy, $gz]
run:
  name: dense-box-$tag
  end_time: $end
  coupling_dt: $cdt
  output_interval: $interval
grid:
  lower: [-$dom, -$dom, -1.0e-3]
  upper: [$dom, $dom, $ztop]
dem:
  substeps: $sub
  threads: THREADS
  max_impact_speed: 1.0
  insertion:
    model: lattice
    lattice: {count: [$n, $n, $nz], origin: [$o, $o, $oz], spacing: [$a, $a, $a]}
    velocity: [0.0, 0.0, 0.0]
  particle: {diameter: $d, density: 1500.0, youngs_modulus: 1.0e7, poisson_ratio: 0.3}
  wall: {model: elastic, elastic: {youngs_modulus: 1.0e7, poisson_ratio: 0.3}}
  floor: {enabled: true, z: 0.0}
  box: {enabled: true, lower: [-$W, -$W, 0.0], upper: [$W, $W, 0.0]}
  neighbor: {skin: $WURSTER_SKIN}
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

# run_wurster CASE CONFIG(with "threads: THREADS") N CORES REP UNTIMED TIMED -> a CSV row
run_wurster() {
  local cs=$1 base=$2 np=$3 cores=$4 rep=$5 untimed=$6 timed=$7
  local stem="${base%.yaml}"
  local cfg="$stem-t$cores.yaml" log="$stem-wurster-c$cores-r$rep.log"
  sed "s/threads: THREADS/threads: $cores/" "$base" > "$cfg"
  local l=$(load1)
  OMP_NUM_THREADS=$cores OMP_WAIT_POLICY=passive /usr/bin/time -v -o "$log.time" \
    "$dem" --standalone "$cfg" --output "$stem-wurster-c$cores-r$rep" > "$log" 2>&1 ||
    { echo "dem-node failed, see $log" >&2; tail -5 "$log" >&2; exit 1; }
  # The interval lines after the first (untimed) one are the timed window.
  local wall last_c
  read -r wall last_c < <(dem_window "$log" "$np" "$untimed")
  awk -v cs="$cs" -v n="$np" -v untimed="$untimed" -v rss="$(rss_of "$log.time")" -v l="$l" -v cores="$cores" -v rep="$rep" \
      -v skin="$WURSTER_SKIN" -v timed="$timed" -v wall="$wall" -v last_c="$last_c" '
    BEGIN { rate = n*timed / wall;
      printf "%s,wurster,%d,%d,%d,%s,%d,%d,%.3f,%.0f,%s,%d,%.0f,%s\n", cs, n, cores, rep, skin, untimed, timed, wall, rate, last_c, rss, rss*1024/n, l }' \
    | sed "s/\$/,$(cpu_cols "$log.time" "$np" "$((untimed + timed))")/" >> "$csv"
  rm -rf "$stem-wurster-c$cores-r$rep"   # particles.h5 of the run: not needed, large
  tail -1 "$csv"
}

# run_liggghts CASE INPUT N CORES REP SKIN UNTIMED TIMED [-var NAME VALUE ...] -> a CSV row
run_liggghts() {
  local cs=$1 input=$2 np=$3 cores=$4 rep=$5 skin=$6 untimed=$7 timed=$8
  shift 8
  local log="$work/$cs-$np-liggghts-c$cores-s$skin-r$rep.log"
  local l=$(load1)
  liggghts_cmd "$cores"
  (cd "$work" && OMP_NUM_THREADS=1 /usr/bin/time -v -o "$log.time" "${LG_CMD[@]}" -in "$input" \
     -log none -nocite -var skin "$skin" "$@" > "$log" 2>&1) ||
    { echo "LIGGGHTS failed, see $log" >&2; tail -5 "$log" >&2; exit 1; }
  # The last loop is the timed window; contacts from the last thermo line.
  local t steps atoms c
  read -r t steps atoms c < <(liggghts_loop "$log")
  awk -v cs="$cs" -v n="$np" -v rss="$(rss_of "$log.time")" -v l="$l" -v cores="$cores" -v rep="$rep" -v skin="$skin" \
      -v untimed="$untimed" -v timed="$timed" -v t="$t" -v steps="$steps" -v atoms="$atoms" -v c="$c" '
    BEGIN { rate = atoms*steps / t;
      printf "%s,liggghts,%d,%d,%d,%s,%d,%d,%.3f,%.0f,%s,%d,%.0f,%s\n", cs, atoms, cores, rep, skin, untimed, timed, t, rate, c, rss, rss*1024/n, l }' \
    | sed "s/\$/,$(cpu_cols "$log.time" "$np" "$((untimed + timed))")/" >> "$csv"
  tail -1 "$csv"
}

# ---- lattice case -------------------------------------------------------------------------
lattice_w() { local n=$1 tag=$2; run_wurster lattice "$work/dense-box-$tag.yaml" "$((n*n*nz))" "$3" "$4" "$SETTLE" "$TIMED"; }
lattice_l() {
  local n=$1 tag=$2
  run_liggghts lattice "$here/liggghts/dense-box.in" "$((n*n*nz))" "$3" "$4" "$5" "$SETTLE" "$TIMED" \
    -var data "lattice-$tag.data" -var W "$(cat "$work/W-$tag")" -var settle "$SETTLE" -var timed "$TIMED" \
    -var gx "$gx" -var gy "$gy" -var gz "$gz"
}

# ---- cylinder case ------------------------------------------------------------------------
R=0.057          # STREA-1 bottom diameter 114 mm (docs/cases.md, Geometry)
count_of() { case "$1" in 12k) echo 12000;; 48k) echo 48000;; 192k) echo 192000;; *) echo "$1";; esac; }

# Common dem-node keys of the cylinder case (material, walls, law); $1 = extra dem keys.
cylinder_yaml() {
  local name=$1 end=$2 interval=$3 top=$4
  cat <<YAML
# cylinder benchmark ($name), generated by run_liggghts_comparison.sh
gravity: [0.0, 0.0, -9.81]
run: {name: $name, end_time: $end, coupling_dt: 1.0e-3, output_interval: $interval}
grid: {lower: [-0.06, -0.06, -0.002], upper: [0.06, 0.06, $top]}
dem:
  substeps: 100
  max_impact_speed: 1.0
  particle: {diameter: $d, density: 1500.0, youngs_modulus: 5.0e6, poisson_ratio: 0.3}
  wall: {model: elastic, elastic: {youngs_modulus: 5.0e6, poisson_ratio: 0.3}}
  floor: {enabled: true, z: 0.0}
  cylinder: {enabled: true, radius: $R, center: [0.0, 0.0, 0.0]}
  # Particles in cell order at the first list build and every 10th (the bed file is in
  # random insertion order; LIGGGHTS sorts its atoms spatially by default, every 1000 steps).
  neighbor: {skin: $WURSTER_SKIN, sort_interval: 10}
  contact:
    normal: hertz
    damping: tsuji
    tangential: history
    rolling: none
    particle_particle: {restitution: 0.6, friction: 0.3}
    particle_wall: {restitution: 0.6, friction: 0.3}
YAML
}

# Pours and settles N pellets (dem-node, 2 threads, not timed); writes the bed for both codes.
# STACK_SIZES (sizes built by stacking, default 192k): instead of pouring, STACK_COPIES
# copies of the settled 48k bed are stacked, each lifted by the depth of the one below
# plus a diameter (same pellets, same x-y positions, so the copies do not overlap; the
# layer above falls at most that gap onto the rough surface below), and settled for
# STACK_SETTLE_TIME s: the 192k pour (0.43 s of a 184 mm column) costs ~9 min of the
# untimed settling, the stack ~4 min after the 48k bed (which is settled anyway).
cylinder_settle() {
  local tag=$1 np=$2
  local stacked=0
  [[ " $STACK_SIZES " == *" $tag "* ]] && stacked=1
  local h t top
  if (( stacked )); then
    (( np % 48000 == 0 )) || { echo "stacking needs a multiple of 48000 pellets, not $np" >&2; exit 2; }
    local copies=$((np / 48000))
    [[ -s "$work/settle-48k/particles.h5" ]] || cylinder_settle 48k 48000
    t=$STACK_SETTLE_TIME
    echo "== cylinder $tag: stacking $copies copies of the settled 48k bed, settling $t s (dem-node, 2 threads, not timed)"
    h=$("$PY" - "$work/settle-48k/particles.h5" "$work/stack-$tag.h5" "$copies" "$d" <<'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r"); k = int(sys.argv[3]); d = float(sys.argv[4])
c = f["frames/count"][-1]; o = f["frames/offset"][-1]
x = f["particles/position"][o:o + c]; v = f["particles/velocity"][o:o + c]; dia = f["particles/diameter"][o:o + c]
lift = x[:, 2].max() - x[:, 2].min() + d   # a copy's depth (centres) + one diameter
xs = np.concatenate([x + [0.0, 0.0, m * lift] for m in range(k)])
with h5py.File(sys.argv[2], "w") as g:   # the particles.h5 layout (libs/io particle_writer.hpp), one frame
    g["frames/time"] = np.array([0.0]); g["frames/step"] = np.array([0], dtype=np.uint64)
    g["frames/offset"] = np.array([0], dtype=np.uint64); g["frames/count"] = np.array([k * c], dtype=np.uint64)
    g["particles/id"] = np.arange(1, k * c + 1, dtype=np.uint64)
    g["particles/position"] = xs; g["particles/velocity"] = np.concatenate([v] * k)
    g["particles/diameter"] = np.concatenate([dia] * k)
print(f"{xs[:, 2].max() + d:.6f}")
PY
)
    top=$(awk -v h="$h" 'BEGIN{printf "%.4f", h + 0.05}')
  else
    # Random placement at a solids fraction of 0.3 (well below the RSA limit of ~0.38, so
    # placement is quick) in the cylinder from z = 0 to H, falling at 0.3 m/s.
    h=$(awk -v n="$np" -v d="$d" -v r="$R" 'BEGIN{pi=atan2(0,-1); printf "%.6f", n*pi*d^3/6 / (0.3*pi*r*r) + d}')
    t=${SETTLE_TIME:-$(awk -v h="$h" 'BEGIN{printf "%.2f", 2*sqrt(2*h/9.81) + 0.05}')}
    top=$(awk -v h="$h" 'BEGIN{printf "%.4f", h + 0.05}')
    echo "== cylinder $tag: pouring $np pellets from H = $h m, settling $t s (dem-node, 2 threads, not timed)"
  fi
  echo "$top" > "$work/top-$tag"
  { cylinder_yaml "cylinder-settle-$tag" "$t" "$(awk -v t="$t" 'BEGIN{printf "%.3f", t/3}')" "$top"
    if (( stacked )); then
      cat <<YAML
  threads: 2
  write_state: false
  insertion: {model: bed_file, bed_file: {path: $work/stack-$tag.h5}}
YAML
    else
      cat <<YAML
  threads: 2
  write_state: false
  insertion:
    model: fill
    seed: 7
    velocity: [0.0, 0.0, -0.3]
    fill: {region: box, target: count, count: $np, box: {lower: [-$R, -$R, 0.0], upper: [$R, $R, $h]}}
YAML
    fi
  } > "$work/cylinder-settle-$tag.yaml"
  local s0=$SECONDS
  OMP_NUM_THREADS=2 OMP_WAIT_POLICY=passive "$dem" --standalone "$work/cylinder-settle-$tag.yaml" \
    --output "$work/settle-$tag" > "$work/cylinder-settle-$tag.log" 2>&1 ||
    { echo "settling failed, see $work/cylinder-settle-$tag.log" >&2; tail -5 "$work/cylinder-settle-$tag.log" >&2; exit 1; }
  grep "t = " "$work/cylinder-settle-$tag.log" | sed 's/^/   /'
  # The last frame: a LIGGGHTS data file (Atoms, Velocities; spin 0) and bed statistics.
  "$PY" - "$work/settle-$tag/particles.h5" "$work/bed-$tag.data" "$R" "$top" <<'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r"); R = float(sys.argv[3]); top = float(sys.argv[4])
c = f["frames/count"][-1]; o = f["frames/offset"][-1]
x = f["particles/position"][o:o + c]; v = f["particles/velocity"][o:o + c]; d = f["particles/diameter"][o:o + c]
m = 2e-3
with open(sys.argv[2], "w") as out:
    out.write(f"cylinder bed settled by dem-node, t = {f['frames/time'][-1]:.4f} s\n\n{c} atoms\n2 atom types\n\n")
    out.write(f"{-R - m:.9g} {R + m:.9g} xlo xhi\n{-R - m:.9g} {R + m:.9g} ylo yhi\n{-2e-3:.9g} {top:.9g} zlo zhi\n\nAtoms\n\n")
    for k in range(c):
        out.write(f"{k + 1} 1 {d[k]:.9g} 1500 {x[k,0]:.12g} {x[k,1]:.12g} {x[k,2]:.12g}\n")
    out.write("\nVelocities\n\n")
    for k in range(c):
        out.write(f"{k + 1} {v[k,0]:.12g} {v[k,1]:.12g} {v[k,2]:.12g} 0 0 0\n")
zs = np.sort(x[:, 2])
h = zs[int(0.98 * c)] + d[0] / 2   # bed top: 98th percentile of the centres + a radius
print(f"   settled bed: {c} pellets, top at {h*1e3:.1f} mm, solids fraction (below the top) "
      f"{np.sum(np.pi*d**3/6) / (np.pi*R*R*h):.3f}, max speed {np.max(np.linalg.norm(v, axis=1)):.3g} m/s")
PY
  echo "   (settling took $((SECONDS - s0)) s)"
  # The floor mesh of LIGGGHTS' vibrating floor: a square of two triangles around the cylinder.
  awk -v a="$(awk -v r="$R" 'BEGIN{print r + 1e-3}')" 'BEGIN{
    printf "solid floor\n";
    printf " facet normal 0 0 1\n  outer loop\n   vertex %g %g 0\n   vertex %g %g 0\n   vertex %g %g 0\n  endloop\n endfacet\n", -a, -a, a, -a, a, a;
    printf " facet normal 0 0 1\n  outer loop\n   vertex %g %g 0\n   vertex %g %g 0\n   vertex %g %g 0\n  endloop\n endfacet\n", -a, -a, a, a, -a, a;
    printf "endsolid floor\n" }' > "$work/floor.stl"
  # dem-node's windows start from the same last frame (positions, velocities; no spin or
  # springs, like LIGGGHTS' read_data).
  for win in dense agitated; do
    local osc=""
    [[ $win == agitated ]] && osc="  floor: {enabled: true, z: 0.0, oscillation: {amplitude: $AMP, frequency: $FREQ}}"
    { cylinder_yaml "cylinder-$win-$tag" "$(awk -v s="$((WARM + TIMED))" 'BEGIN{printf "%.9g", s*1e-5}')" \
        "$(awk -v s="$WARM" 'BEGIN{printf "%.9g", s*1e-5}')" "$top" | grep -v "^  floor:"
      [[ -n $osc ]] && echo "$osc" || echo "  floor: {enabled: true, z: 0.0}"
      cat <<YAML
  threads: THREADS
  write_state: false
  insertion: {model: bed_file, bed_file: {path: $work/settle-$tag/particles.h5}}
YAML
    } > "$work/cylinder-$win-$tag.yaml"
  done
}
cylinder_w() { local tag=$1 win=$2; run_wurster "cylinder-$win" "$work/cylinder-$win-$tag.yaml" "$(count_of "$tag")" "$3" "$4" "$WARM" "$TIMED"; }
cylinder_l() {
  local tag=$1 win=$2 ag=0
  [[ $win == agitated ]] && ag=1
  run_liggghts "cylinder-$win" "$here/liggghts/cylinder-bed.in" "$(count_of "$tag")" "$3" "$4" "$5" "$WARM" "$TIMED" \
    -var data "bed-$tag.data" -var R "$R" -var warm "$WARM" -var timed "$TIMED" -var agitate "$ag" \
    -var amp "$AMP" -var period "$(awk -v f="$FREQ" 'BEGIN{printf "%.9g", 1/f}')" -var floor_stl floor.stl
}

echo "== machine: $(nproc) cores, $(uptime)"
src="$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt" 2>/dev/null)"
echo "== dem-node: $dem (source ${src:-?}, commit $(git -C "${src:-$here}" rev-parse --short HEAD 2>/dev/null || echo '?'))"
echo "== liggghts: $liggghts, mpirun: ${mpirun_cmd[*]:-none}"
echo "== cases: $CASES; sizes: $SIZES; cores: $CORES; repeats: $REPEATS; dt 1e-5 s; work files in $work"
echo "== lattice: settle $SETTLE + timed $TIMED steps; cylinder: warm $WARM + timed $TIMED steps per window, floor A = $AMP m at $FREQ Hz"

best_skin="${LIGGGHTS_SKIN:-}"
WARM_ALL=$WARM TIMED_ALL=$TIMED
for size in $SIZES; do
  wv="WARM_$size" tv="TIMED_$size"
  WARM=${!wv:-$WARM_ALL} TIMED=${!tv:-$TIMED_ALL}
  (( WARM % 100 == 0 && TIMED % WARM == 0 )) || { echo "$size: WARM must be a multiple of 100 and TIMED of WARM" >&2; exit 2; }
  for cs in $CASES; do
    if [[ $cs == lattice ]]; then
      n=$(nxy_of "$size")
      write_cases "$n" "$size"
      wins="box"
    else
      cylinder_settle "$size" "$(count_of "$size")"
      wv="WINDOWS_$size"
      wins=${!wv:-dense agitated}
    fi
    for win in $wins; do
      if [[ -z "$best_skin" ]]; then
        echo "== LIGGGHTS skin scan ($cs $win, $size, 1 core): $SKINS"
        best_rate=0
        for s in $SKINS; do
          if [[ $cs == lattice ]]; then row=$(lattice_l "$n" "$size" 1 0 "$s"); else row=$(cylinder_l "$size" "$win" 1 0 "$s"); fi
          echo "$row"
          r=$(cut -d, -f10 <<<"$row")
          if (( r > best_rate )); then best_rate=$r; best_skin=$s; fi
        done
        echo "== LIGGGHTS skin chosen: $best_skin m"
      fi
      for cores in $CORES; do
        for rep in $(seq 1 "$REPEATS"); do   # interleaved, so both codes see the same load
          if [[ $cs == lattice ]]; then
            lattice_w "$n" "$size" "$cores" "$rep"
            lattice_l "$n" "$size" "$cores" "$rep" "$best_skin"
          else
            cylinder_w "$size" "$win" "$cores" "$rep"
            cylinder_l "$size" "$win" "$cores" "$rep" "$best_skin"
          fi
        done
      done
    done
  done
done

# Keep the logs and configs, drop the bulky outputs (particles.h5, data files).
rm -rf "$work"/settle-*/ "$work"/lattice-*.data "$work"/bed-*.data "$work"/stack-*.h5

# Summary: best of the repeats (skin-scan rows, repeat 0, count only at the chosen skin).
echo
echo "== $(uptime)"
python3 - "$csv" "$best_skin" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
skin = sys.argv[2]
rows = [r for r in rows if not (r["code"] == "liggghts" and r["skin_m"] != skin) and r["repeat"] != "0"]
best = {}
for r in rows:
    k = (r["case"], r["code"], int(r["particles"]), int(r["cores"]))
    if k not in best or float(r["particle_steps_per_s"]) > float(best[k]["particle_steps_per_s"]):
        best[k] = r
def cpu_best(cs, code, n, c):
    v = [float(r["particle_steps_per_cpu_s_whole_run"]) for r in rows if r["case"] == cs and r["code"] == code
         and int(r["particles"]) == n and int(r["cores"]) == c]
    return max(v) if v else float("nan")
cases = sorted({k[0] for k in best}); sizes = sorted({k[2] for k in best}); cores = sorted({k[3] for k in best})
out = sys.argv[1].replace(".csv", "-summary.csv")
with open(out, "w") as f:
    f.write("case,particles,cores,wurster_psps,liggghts_psps,ratio_wurster_over_liggghts,wurster_rss_B_per_particle,liggghts_rss_B_per_particle,wurster_contacts,liggghts_contacts,liggghts_skin_m,wurster_psps_per_cpu_s,liggghts_psps_per_cpu_s,ratio_cpu\n")
    print(f"{'case':>17} {'particles':>9} {'cores':>5} {'wurster p-s/s':>14} {'liggghts p-s/s':>15} {'ratio':>6} {'W B/part':>9} {'L B/part':>9} {'W contacts':>10} {'L contacts':>10} {'W p-s/cpu-s':>12} {'L p-s/cpu-s':>12} {'ratio':>6}")
    for cs in cases:
        for n in sizes:
            for c in cores:
                w, l = best.get((cs, "wurster", n, c)), best.get((cs, "liggghts", n, c))
                if not w or not l:
                    continue
                wr, lr = float(w["particle_steps_per_s"]), float(l["particle_steps_per_s"])
                wc, lc = cpu_best(cs, "wurster", n, c), cpu_best(cs, "liggghts", n, c)
                print(f"{cs:>17} {n:>9} {c:>5} {wr:>14.3e} {lr:>15.3e} {wr/lr:>6.2f} {float(w['rss_per_particle_B']):>9.0f} {float(l['rss_per_particle_B']):>9.0f} {w['contacts_pp']:>10} {l['contacts_pp']:>10} {wc:>12.3e} {lc:>12.3e} {wc/lc:>6.2f}")
                f.write(f"{cs},{n},{c},{wr:.0f},{lr:.0f},{wr/lr:.3f},{w['rss_per_particle_B']},{l['rss_per_particle_B']},{w['contacts_pp']},{l['contacts_pp']},{skin},{wc:.0f},{lc:.0f},{wc/lc:.3f}\n")
# Marginal memory per particle (peak RSS difference between the two largest sizes, 1 core).
for cs in cases:
    for code in ("wurster", "liggghts"):
        pts = sorted((int(r["particles"]), int(r["peak_rss_kB"])) for r in rows if r["case"] == cs and r["code"] == code and r["cores"] == "1")
        if len({p[0] for p in pts}) >= 2:
            big = max(p[0] for p in pts); small = max(p[0] for p in pts if p[0] < big)
            rb = min(p[1] for p in pts if p[0] == big); rs = min(p[1] for p in pts if p[0] == small)
            print(f"{cs} {code}: marginal peak RSS {1024*(rb-rs)/(big-small):.0f} B/particle ({small}->{big}, 1 core)")
print(f"LIGGGHTS skin: {skin} m; rows: {sys.argv[1]}; summary: {out}")
PY
