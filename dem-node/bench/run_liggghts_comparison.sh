#!/usr/bin/env bash
# Dense-bed benchmark: Wurster dem-node (standalone) vs LIGGGHTS 3.8, same case, same run.
#
#   dem-node/bench/run_liggghts_comparison.sh [BUILD_DIR]     (default: ../../build from here)
#
# Case: a simple-cubic lattice of 1.75 mm pellets at spacing = diameter (touching), 25
# layers, in a box of four side walls and a floor, 10 nm of clearance to each wall. Gravity
# (9.81 m/s2) is tilted by 4.1 degrees toward the +x+y corner (components 0.5, 0.5, -9.7845),
# which pushes the block into that corner so it jams laterally: in the settled state every
# particle has its 6 lattice neighbours in contact (about 3 contacts per particle, as in a
# random dense bed), plus the wall contacts. Settled for SETTLE steps, then timed for TIMED
# steps at dt = 1e-5 s. Both codes get the same positions (dem.insertion.lattice for
# dem-node, a read_data file with the same coordinates for LIGGGHTS) and the same walls.
# (A lattice with gaps does not settle into a dense bed: the columns stay apart, and
# dem-node's insertion has no jitter to break the symmetry; a poured random bed would need
# ~1e5 settling steps and a bed file, which the standalone mode cannot load yet.)
# Environment knobs (defaults in brackets):
#   SIZES [12k 48k]  (12k = 22x22x25 = 12,100; 48k = 44x44x25 = 48,400; 192k = 88x88x25 = 193,600)
#   CORES [1 2]      (dem.threads + OMP_NUM_THREADS for dem-node, mpirun -np for LIGGGHTS)
#   REPEATS [2]      (best of REPEATS is reported)
#   SETTLE [1000] TIMED [1000]  (steps; TIMED must be a multiple of SETTLE)
#   SKINS [1e-4 2.5e-4 5e-4]   (LIGGGHTS skins tried at the first size, 1 core, best kept)
#   LIGGGHTS_SKIN [unset]      (set: use this skin, skip the scan)
#   WURSTER_SKIN [2.5e-4]      (dem.neighbor.skin, dem-node's default)
#   OUT [dem-node/bench/results]
# Output: OUT/liggghts_comparison-STAMP.csv (every run), ...-summary.csv (best of repeats,
# ratio, memory) and OUT/work-STAMP/ (generated inputs and the logs of both codes).
# Peak RSS comes from /usr/bin/time -v; for mpirun -np 2 it is the largest rank.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="${1:-$here/../../build}"
build="$(cd "$build" && pwd)"
dem="$build/bin/dem-node"
liggghts="${LIGGGHTS:-$(command -v liggghts || true)}"
[[ -x "$dem" ]] || { echo "no dem-node at $dem (build it: cmake --build $build --target dem-node)" >&2; exit 2; }
[[ -n "$liggghts" ]] || { echo "liggghts not found (apt-get install -y liggghts)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "/usr/bin/time missing (apt-get install -y time)" >&2; exit 2; }

SIZES="${SIZES:-12k 48k}"
CORES="${CORES:-1 2}"
REPEATS="${REPEATS:-2}"
SETTLE="${SETTLE:-1000}"
TIMED="${TIMED:-1000}"
SKINS="${SKINS:-1e-4 2.5e-4 5e-4}"
WURSTER_SKIN="${WURSTER_SKIN:-2.5e-4}"
OUT="${OUT:-$here/results}"
(( TIMED % SETTLE == 0 )) || { echo "TIMED must be a multiple of SETTLE" >&2; exit 2; }

mpirun_cmd=()
if command -v mpirun >/dev/null; then
  mpirun_cmd=(mpirun --oversubscribe --bind-to none --mca mpi_yield_when_idle 1 -x OMP_NUM_THREADS)
  [[ "$(id -u)" == 0 ]] && mpirun_cmd+=(--allow-run-as-root)
fi

stamp="$(date -u +%Y%m%dT%H%M%SZ)"
work="$OUT/work-$stamp"
mkdir -p "$work"
csv="$OUT/liggghts_comparison-$stamp.csv"
echo "code,particles,cores,repeat,skin_m,settle_steps,timed_steps,timed_wall_s,particle_steps_per_s,contacts_pp,peak_rss_kB,rss_per_particle_B,load1,cpu_s_whole_run,particle_steps_per_cpu_s_whole_run" > "$csv"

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

load1() { cut -d' ' -f1 /proc/loadavg; }
rss_of() { awk -F': ' '/Maximum resident set size/{print $2}' "$1"; }
# user + system CPU seconds of the whole process (settling + timed window + start-up), and
# particle-steps per CPU second over it: less sensitive to other users of a shared machine.
cpu_cols() {
  awk -F': ' -v n="$2" -v steps="$((SETTLE + TIMED))" '/User time/{u=$2} /System time/{s=$2}
    END{printf "%.2f,%.0f", u+s, n*steps/(u+s)}' "$1"
}

# run_wurster TAG N CORES REP -> appends a CSV row, echoes rate
run_wurster() {
  local tag=$1 np=$2 cores=$3 rep=$4
  local cfg="$work/dense-box-$tag-t$cores.yaml" log="$work/wurster-$tag-c$cores-r$rep.log"
  sed "s/threads: THREADS/threads: $cores/" "$work/dense-box-$tag.yaml" > "$cfg"
  local l=$(load1)
  OMP_NUM_THREADS=$cores OMP_WAIT_POLICY=passive /usr/bin/time -v -o "$log.time" \
    "$dem" --standalone "$cfg" --output "$work/wurster-$tag-c$cores-r$rep" > "$log" 2>&1
  # Interval lines after the first (settling) one are the timed window ("... R particle-steps/s,
# wall W s").
  awk -v n="$np" -v settle="$SETTLE" -v rss="$(rss_of "$log.time")" -v l="$l" -v cores="$cores" -v rep="$rep" \
      -v skin="$WURSTER_SKIN" -v timed="$TIMED" '
    /particle-steps\/s/ && /t = / { k++; if (k == 1) next;
      for (f = 1; f <= NF; f++) { if ($f == "contacts") c = $(f+1); if ($f ~ /^particle-steps\/s,?$/) r = $(f-1) }
      sub(",", "", c); wall += n*settle / r; last_c = c }
    END { rate = n*timed / wall;
      printf "wurster,%d,%d,%d,%s,%d,%d,%.3f,%.0f,%s,%d,%.0f,%s\n", n, cores, rep, skin, settle, timed, wall, rate, last_c, rss, rss*1024/n, l }' \
    "$log" | sed "s/\$/,$(cpu_cols "$log.time" "$np")/" >> "$csv"
  tail -1 "$csv"
}

run_liggghts() {
  local tag=$1 np=$2 cores=$3 rep=$4 skin=$5
  local log="$work/liggghts-$tag-c$cores-s$skin-r$rep.log"
  local l=$(load1)
  local cmd=("$liggghts")
  [[ ${#mpirun_cmd[@]} -gt 0 ]] && cmd=("${mpirun_cmd[@]}" -np "$cores" "$liggghts")
  (cd "$work" && OMP_NUM_THREADS=1 /usr/bin/time -v -o "$log.time" "${cmd[@]}" -in "$here/liggghts/dense-box.in" \
     -log none -nocite -var data "lattice-$tag.data" -var W "$(cat "W-$tag")" -var skin "$skin" \
     -var settle "$SETTLE" -var timed "$TIMED" \
     -var gx "$gx" -var gy "$gy" -var gz "$gz" > "$log" 2>&1)
  # Last "Loop time of T on P procs for S steps with N atoms" is the timed window; contacts
  # from the last thermo line.
  awk -v n="$np" -v rss="$(rss_of "$log.time")" -v l="$l" -v cores="$cores" -v rep="$rep" -v skin="$skin" \
      -v settle="$SETTLE" -v timed="$TIMED" '
    /^Loop time of/ { t = $4; steps = $9; atoms = $12 }
    $1 ~ /^[0-9]+$/ && NF == 4 { c = $4 }
    END { rate = atoms*steps / t;
      printf "liggghts,%d,%d,%d,%s,%d,%d,%.3f,%.0f,%s,%d,%.0f,%s\n", atoms, cores, rep, skin, settle, timed, t, rate, c, rss, rss*1024/n, l }' \
    "$log" | sed "s/\$/,$(cpu_cols "$log.time" "$np")/" >> "$csv"
  tail -1 "$csv"
}

echo "== machine: $(nproc) cores, $(uptime)"
src="$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt" 2>/dev/null)"
echo "== dem-node: $dem (source ${src:-?}, commit $(git -C "${src:-$here}" rev-parse --short HEAD 2>/dev/null || echo '?'))"
echo "== liggghts: $liggghts, mpirun: ${mpirun_cmd[*]:-none}"
echo "== settle $SETTLE steps, timed $TIMED steps, dt 1e-5 s; work files in $work"

best_skin="${LIGGGHTS_SKIN:-}"
for size in $SIZES; do
  n=$(nxy_of "$size"); np=$((n*n*nz))
  write_cases "$n" "$size"
  if [[ -z "$best_skin" ]]; then
    echo "== LIGGGHTS skin scan at $np particles, 1 core: $SKINS"
    best_rate=0
    for s in $SKINS; do
      row=$(run_liggghts "$size" "$np" 1 0 "$s")
      r=$(cut -d, -f9 <<<"$row")
      if (( r > best_rate )); then best_rate=$r; best_skin=$s; fi
    done
    echo "== LIGGGHTS skin chosen: $best_skin m"
  fi
  for cores in $CORES; do
    for rep in $(seq 1 "$REPEATS"); do   # interleaved, so both codes see the same load
      run_wurster "$size" "$np" "$cores" "$rep"
      run_liggghts "$size" "$np" "$cores" "$rep" "$best_skin"
    done
  done
done

# Keep the logs and configs, drop the bulky outputs (particles.h5, lattice data files).
rm -rf "$work"/wurster-*-r*/ "$work"/lattice-*.data

# Summary: best of the repeats (skin-scan rows, repeat 0, count only at the chosen skin).
echo
echo "== $(uptime)"
python3 - "$csv" "$best_skin" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
skin = sys.argv[2]
best = {}
for r in rows:
    if r["code"] == "liggghts" and r["skin_m"] != skin:
        continue
    k = (r["code"], int(r["particles"]), int(r["cores"]))
    if k not in best or float(r["particle_steps_per_s"]) > float(best[k]["particle_steps_per_s"]):
        best[k] = r
def cpu_best(code, n, c):
    v = [float(r["particle_steps_per_cpu_s_whole_run"]) for r in rows if r["code"] == code and int(r["particles"]) == n
         and int(r["cores"]) == c and (code != "liggghts" or r["skin_m"] == skin) and r.get("particle_steps_per_cpu_s_whole_run")]
    return max(v) if v else float("nan")
sizes = sorted({k[1] for k in best}); cores = sorted({k[2] for k in best})
out = sys.argv[1].replace(".csv", "-summary.csv")
with open(out, "w") as f:
    f.write("particles,cores,wurster_psps,liggghts_psps,ratio_wurster_over_liggghts,wurster_rss_B_per_particle,liggghts_rss_B_per_particle,wurster_contacts,liggghts_contacts,liggghts_skin_m,wurster_psps_per_cpu_s,liggghts_psps_per_cpu_s\n")
    print(f"{'particles':>9} {'cores':>5} {'wurster p-s/s':>14} {'liggghts p-s/s':>15} {'ratio':>6} {'W B/part':>9} {'L B/part':>9} {'W contacts':>10} {'L contacts':>10} {'W p-s/cpu-s':>12} {'L p-s/cpu-s':>12}")
    for n in sizes:
        for c in cores:
            w, l = best.get(("wurster", n, c)), best.get(("liggghts", n, c))
            if not w or not l:
                continue
            wr, lr = float(w["particle_steps_per_s"]), float(l["particle_steps_per_s"])
            print(f"{n:>9} {c:>5} {wr:>14.3e} {lr:>15.3e} {wr/lr:>6.2f} {float(w['rss_per_particle_B']):>9.0f} {float(l['rss_per_particle_B']):>9.0f} {w['contacts_pp']:>10} {l['contacts_pp']:>10} {cpu_best('wurster', n, c):>12.3e} {cpu_best('liggghts', n, c):>12.3e}")
            f.write(f"{n},{c},{wr:.0f},{lr:.0f},{wr/lr:.3f},{w['rss_per_particle_B']},{l['rss_per_particle_B']},{w['contacts_pp']},{l['contacts_pp']},{skin},{cpu_best('wurster', n, c):.0f},{cpu_best('liggghts', n, c):.0f}\n")
# Marginal memory per particle (peak RSS difference between the two largest sizes, 1 core).
for code in ("wurster", "liggghts"):
    pts = sorted((int(r["particles"]), int(r["peak_rss_kB"])) for r in rows if r["code"] == code and r["cores"] == "1")
    if len({p[0] for p in pts}) >= 2:
        big = max(p[0] for p in pts); small = max(p[0] for p in pts if p[0] < big)
        rb = min(p[1] for p in pts if p[0] == big); rs = min(p[1] for p in pts if p[0] == small)
        print(f"{code}: marginal peak RSS {1024*(rb-rs)/(big-small):.0f} B/particle ({small}->{big}, 1 core)")
print(f"LIGGGHTS skin: {skin} m; rows: {sys.argv[1]}; summary: {out}")
PY
