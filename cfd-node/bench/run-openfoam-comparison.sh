#!/usr/bin/env bash
# Same single-phase case in cfd-node's fv kernel and in OpenFOAM (issue 4, item 8):
# a 3D lid-driven cavity, unit cube, lid z = 1 moving at 1 m/s along x, nu = 1e-3
# (Re = 1000), started from rest, N^3 uniform cells, fixed step dt = C h / U_lid (same
# Courant number C in both codes), STEPS steps, 1 and 2 cores.
#   fv:       fv_cavity_bench (BDF2 projection, van Leer TVD convection, explicit stress,
#             multigrid-preconditioned CG for the pressure to a relative residual TOL).
#   OpenFOAM: icoFoam (PISO, 2 correctors), ddt backward, div(phi,U) Gauss limitedLinearV 1
#             (TVD), p: GAMG (GaussSeidel smoother) tolerance 1e-6 relTol 0.05, pFinal
#             relTol 0 (the PISO defaults of the icoFoam cavity tutorial, with GAMG),
#             U: smoothSolver symGaussSeidel 1e-5. 2 cores: decomposePar (simple, 1 1 2) +
#             mpirun -np 2 icoFoam -parallel.
# Measured: wall time per step (time stamps of the per-step log lines, steps 2..STEPS, so
# mesh reading / start-up and the first projection from rest are excluded in both codes)
# and CPU time per step of the (master) process; per million cells; ratio OpenFOAM / fv
# (> 1: fv faster).
# Usage: cfd-node/bench/run-openfoam-comparison.sh [BUILD_DIR]
#   env: SIZES (default "64 96"), STEPS (default 12), COURANT (0.25), CORES ("1 2"),
#        TOL (1e-6), OUT (default cfd-node/bench/results)
set -euo pipefail
src="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$src/build}"
sizes="${SIZES:-64 96}"
steps="${STEPS:-12}"
courant="${COURANT:-0.25}"
cores="${CORES:-1 2}"
tol="${TOL:-1e-6}"
out="${OUT:-$src/cfd-node/bench/results}"
nu=1e-3
mkdir -p "$out"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
bench="$build/bin/fv_cavity_bench"
[ -x "$bench" ] || { echo "missing $bench (cmake --build $build --target fv_cavity_bench)" >&2; exit 2; }
command -v icoFoam >/dev/null || { echo "OpenFOAM not found (apt-get install openfoam)" >&2; exit 2; }
set +u
# shellcheck disable=SC1091
source /usr/share/openfoam/etc/bashrc >/dev/null 2>&1 || true
set -u
stamp="$(date -u +%Y%m%dT%H%MZ)"
csv="$out/openfoam-comparison.csv"
txt="$out/openfoam-comparison.txt"
echo "code,cells_per_side,cores,steps,wall_per_step_s,cpu_per_step_s,wall_per_step_per_Mcell_s,cpu_per_step_per_Mcell_s" > "$csv"
{
  echo "# lid-driven cavity, Re 1000, Courant $courant, $steps steps (2..$steps timed), $(date -u)"
  echo "# machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
  echo "# load before: $(uptime)"
} > "$txt"

mkcase() {  # DIR N STEPS DT
  local d=$1 n=$2 st=$3 dt=$4
  mkdir -p "$d/system" "$d/constant" "$d/0"
  hdr() { printf 'FoamFile { version 2.0; format ascii; class %s; object %s; }\n' "$1" "$2"; }
  { hdr dictionary blockMeshDict; cat <<B
convertToMeters 1;
vertices ((0 0 0) (1 0 0) (1 1 0) (0 1 0) (0 0 1) (1 0 1) (1 1 1) (0 1 1));
blocks (hex (0 1 2 3 4 5 6 7) ($n $n $n) simpleGrading (1 1 1));
edges ();
boundary (
  movingWall { type wall; faces ((4 5 6 7)); }
  fixedWalls { type wall; faces ((0 3 2 1) (0 4 7 3) (1 2 6 5) (0 1 5 4) (3 7 6 2)); }
);
mergePatchPairs ();
B
  } > "$d/system/blockMeshDict"
  local end
  end=$(awk "BEGIN{printf \"%.12g\", $st*$dt}")
  { hdr dictionary controlDict; cat <<B
application icoFoam; startFrom startTime; startTime 0; stopAt endTime; endTime $end;
deltaT $dt; writeControl timeStep; writeInterval $st; purgeWrite 0; writeFormat ascii;
writePrecision 8; writeCompression off; timeFormat general; timePrecision 10;
runTimeModifiable false;
B
  } > "$d/system/controlDict"
  { hdr dictionary fvSchemes; cat <<B
ddtSchemes { default backward; }
gradSchemes { default Gauss linear; }
divSchemes { default none; div(phi,U) Gauss limitedLinearV 1; }
laplacianSchemes { default Gauss linear orthogonal; }
interpolationSchemes { default linear; }
snGradSchemes { default orthogonal; }
B
  } > "$d/system/fvSchemes"
  { hdr dictionary fvSolution; cat <<B
solvers {
  p { solver GAMG; smoother GaussSeidel; tolerance 1e-6; relTol 0.05; }
  pFinal { \$p; relTol 0; }
  U { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-5; relTol 0; }
}
PISO { nCorrectors 2; nNonOrthogonalCorrectors 0; pRefCell 0; pRefValue 0; }
B
  } > "$d/system/fvSolution"
  { hdr dictionary decomposeParDict; echo "numberOfSubdomains 2; method simple; coeffs { n (1 1 2); delta 0.001; }"; } \
    > "$d/system/decomposeParDict"
  { hdr dictionary transportProperties; echo "nu [0 2 -1 0 0 0 0] $nu;"; } > "$d/constant/transportProperties"
  { hdr volVectorField U; cat <<B
dimensions [0 1 -1 0 0 0 0]; internalField uniform (0 0 0);
boundaryField { movingWall { type fixedValue; value uniform (1 0 0); } fixedWalls { type noSlip; } }
B
  } > "$d/0/U"
  { hdr volScalarField p; cat <<B
dimensions [0 2 -2 0 0 0 0]; internalField uniform 0;
boundaryField { movingWall { type zeroGradient; } fixedWalls { type zeroGradient; } }
B
  } > "$d/0/p"
}

# Time-stamps every line of a command's output ($EPOCHREALTIME, no fork per line).
stamped() { "$@" 2>&1 | while IFS= read -r line; do printf '%s %s\n' "$EPOCHREALTIME" "$line"; done; }

# From a stamped icoFoam log: wall and CPU per step over steps 2..S (ExecutionTime lines).
of_rates() {  # LOG CELLS
  awk -v cells="$2" '/ExecutionTime =/ { n++; t[n] = $1; for (i = 1; i <= NF; i++) if ($i == "ExecutionTime") c[n] = $(i + 2) }
    END { if (n < 2) { print "nan nan nan nan"; exit }
          w = (t[n] - t[1]) / (n - 1); u = (c[n] - c[1]) / (n - 1);
          printf "%.5f %.5f %.5f %.5f\n", w, u, w / (cells * 1e-6), u / (cells * 1e-6) }' "$1"
}

for n in $sizes; do
  cells=$((n * n * n))
  dt=$(awk "BEGIN{printf \"%.12g\", $courant / $n}")
  for np in $cores; do
    echo "== fv $n^3, $np thread(s)" | tee -a "$txt"
    OMP_WAIT_POLICY=passive "$bench" --cells "$n" --steps "$steps" --threads "$np" --courant "$courant" \
      --tol "$tol" > "$work/fv.log"
    grep -E "^(cavity|u_x|summary)" "$work/fv.log" | tee -a "$txt"
    read -r w c wm cm < <(awk '/^summary:/ { for (i = 1; i <= NF; i++) { if ($i == "wall_per_step") w = $(i+1);
      if ($i == "cpu_per_step") c = $(i+1); if ($i == "wall_per_step_per_Mcell") wm = $(i+1);
      if ($i == "cpu_per_step_per_Mcell") cm = $(i+1) } print w, c, wm, cm }' "$work/fv.log")
    echo "fv,$n,$np,$steps,$w,$c,$wm,$cm" >> "$csv"
    eval "fv_${n}_${np}=$wm"
    eval "fvcpu_${n}_${np}=$cm"

    echo "== OpenFOAM icoFoam $n^3, $np core(s)" | tee -a "$txt"
    case="$work/of$n-$np"
    mkcase "$case" "$n" "$steps" "$dt"
    (cd "$case" && blockMesh > log.blockMesh 2>&1)
    if [ "$np" = 1 ]; then
      (cd "$case" && stamped icoFoam > log.icoFoam)
    else
      (cd "$case" && decomposePar > log.decomposePar 2>&1 &&
        stamped mpirun --allow-run-as-root --oversubscribe -np "$np" icoFoam -parallel > log.icoFoam)
    fi
    grep -E "GAMG|ExecutionTime" "$case/log.icoFoam" | tail -3 | cut -d' ' -f2- | tee -a "$txt"
    read -r w c wm cm < <(of_rates "$case/log.icoFoam" "$cells")
    echo "openfoam,$n,$np,$steps,$w,$c,$wm,$cm" >> "$csv"
    echo "OpenFOAM: wall_per_step $w cpu_per_step $c wall_per_step_per_Mcell $wm cpu_per_step_per_Mcell $cm" | tee -a "$txt"
    fvv="fv_${n}_${np}"
    fvc="fvcpu_${n}_${np}"
    echo "ratio OpenFOAM / fv per cell-step, $n^3, $np core(s): wall $(awk "BEGIN{printf \"%.3f\", $wm / ${!fvv}}"), CPU $(awk "BEGIN{printf \"%.3f\", $cm / ${!fvc}}")" | tee -a "$txt"
    if [ "$np" = 1 ]; then
      # The same centre-line samples as fv_cavity_bench prints: u_x at x = 0.5 (mean of the
      # two cells either side), y = (n/2 + 0.5) h, z = (k + 0.5) h, k = n/8, 2n/8, ...
      last="$(cd "$case" && ls -d [0-9]* | sort -g | tail -1)"
      awk -v n="$n" 'BEGIN { inlist = 0; c = -1 }
        inlist == 0 && /^internalField/ { inlist = 1; next }
        inlist == 1 && /^\(/ { inlist = 2; next }
        inlist == 2 && /^\)/ { inlist = 3 }
        inlist == 2 { c++; gsub(/[()]/, ""); split($0, v, " "); ux[c] = v[1] }
        END { j = int(n / 2); printf "OpenFOAM u_x(z) at x = 0.5, y = %.4f:", (j + 0.5) / n;
              for (k = int(n / 8); k < n; k += int(n / 8)) {
                a = ux[(n / 2 - 1) + n * (j + n * k)]; b = ux[(n / 2) + n * (j + n * k)];
                printf " z=%.3f %.5f", (k + 0.5) / n, 0.5 * (a + b) } printf "\n" }' \
        "$case/$last/U" | tee -a "$txt"
    fi
    rm -rf "$case"
  done
done
echo "# load after: $(uptime)" >> "$txt"
echo "results: $csv, $txt"
