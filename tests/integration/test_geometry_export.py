"""`wurster geometry export` (issue 14): the STREA-1 vessel of configs/strea1/base.yaml as
one STL per wall part, ASCII and binary, read back here as a user's program would (the
library's own checks of the mesh are the geometry.Tessellate.* unit tests): the parts are
named and non-empty, every vertex lies on the analytic part it belongs to, the binary file
has the 84 + 50 n bytes of its header's n, and bad options are refused with exit code 2
naming the option."""
import math
import os
import struct
import subprocess

import harness as h

cfg = os.path.join(h.SOURCE, "configs", "strea1", "base.yaml")
out = h.tmpdir("geometry_export")
tol = 2e-5
run = subprocess.run([h.exe("wurster"), "geometry", "export", cfg, "--output", out,
                      "--tolerance", str(tol), "--max-edge", "5e-3"], capture_output=True, text=True)
h.check(run.returncode == 0, f"export succeeds\n{run.stderr}")
parts = ["base", "bowl", "connection", "cone", "chamber", "top", "wurster_tube"]
h.check(sorted(os.listdir(out)) == sorted(p + ".stl" for p in parts), f"one file per wall part: {os.listdir(out)}")


def ascii_vertices(path):
    with open(path) as f:
        return [tuple(map(float, line.split()[1:4])) for line in f if line.strip().startswith("vertex")]


# The STREA-1 outer wall of docs/cases.md, Geometry (base case H_t 150 mm, H_p 15 mm), in
# (rho, z) per part: base 0..26 mm at z 0, bowl (26, 0) -> (57, 17), connection r 57 from 17
# to 20, cone (57, 20) -> (125, 240), chamber r 125 to z 400, top at z 400.
def off_surface(part, rho, z):
    if part == "base":
        return abs(z) if rho <= 0.026 + tol else 1.0
    if part == "top":
        return abs(z - 0.4) if rho <= 0.125 + tol else 1.0
    if part == "connection":
        return abs(rho - 0.057) if 0.017 - 1e-12 <= z <= 0.020 + 1e-12 else 1.0
    if part == "chamber":
        return abs(rho - 0.125) if 0.24 - 1e-12 <= z <= 0.4 + 1e-12 else 1.0
    (r0, z0), (r1, z1) = {"bowl": ((0.026, 0.0), (0.057, 0.017)),
                          "cone": ((0.057, 0.020), (0.125, 0.240))}[part]
    # distance to the line through the two profile points, if between them
    dr, dz = r1 - r0, z1 - z0
    t = ((rho - r0) * dr + (z - z0) * dz) / (dr * dr + dz * dz)
    return abs((rho - r0) * dz - (z - z0) * dr) / math.hypot(dr, dz) if -1e-9 <= t <= 1 + 1e-9 else 1.0


for p in parts:
    v = ascii_vertices(os.path.join(out, p + ".stl"))
    h.check(len(v) > 0 and len(v) % 3 == 0, f"{p}: {len(v) // 3} triangles")
    if p == "wurster_tube":
        # Tube wall: r 24..25 mm between z = 15 and 165 mm; a vertex is on one of its faces.
        bad = [x for x in v if not (
            (abs(math.hypot(x[0], x[1]) - 0.024) < 1e-12 or abs(math.hypot(x[0], x[1]) - 0.025) < 1e-12
             or abs(x[2] - 0.015) < 1e-12 or abs(x[2] - 0.165) < 1e-12)
            and 0.015 - 1e-12 <= x[2] <= 0.165 + 1e-12)]
    else:
        # 1e-12 m: the vertices are profile points revolved, exact up to the rounding of
        # cos/sin and 17 printed digits (~1e-17 m); a misplaced vertex is off by >= 1e-6 m.
        bad = [x for x in v if off_surface(p, math.hypot(x[0], x[1]), x[2]) > 1e-12]
    h.check(not bad, f"{p}: every vertex on its analytic surface (first off: {bad[:1]})")

binout = h.tmpdir("geometry_export_bin")
run = subprocess.run([h.exe("wurster"), "geometry", "export", cfg, "--output", binout, "--format", "binary"],
                     capture_output=True, text=True)
h.check(run.returncode == 0, f"binary export succeeds\n{run.stderr}")
for p in parts:
    data = open(os.path.join(binout, p + ".stl"), "rb").read()
    n = struct.unpack("<I", data[80:84])[0]
    h.check(n > 0 and len(data) == 84 + 50 * n, f"{p}.stl binary: {n} triangles, {len(data)} bytes")

for args, word in ((["--tolerance", "0"], "chordal tolerance"), (["--format", "obj"], "--format obj"),
                   (["--max-edge", "x"], "--max-edge x")):
    run = subprocess.run([h.exe("wurster"), "geometry", "export", cfg, "--output", h.tmpdir("ge_bad")] + args,
                         capture_output=True, text=True)
    h.check(run.returncode == 2 and word in run.stderr, f"{' '.join(args)}: exit 2 naming it ({run.stderr.strip()[:200]})")
run = subprocess.run([h.exe("wurster"), "geometry", "export", cfg], capture_output=True, text=True)
h.check(run.returncode == 2 and "--output" in run.stderr, "no --output: exit 2 naming it")
