#!/usr/bin/env python3
"""ctest driver for wurster-drag: runs it, checks the CSV rows and that the SVG is XML.

usage: check_explorer.py PATH/TO/wurster-drag OUTPUT_DIR
"""
import csv
import math
import os
import shutil
import subprocess
import sys
import xml.dom.minidom


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run(exe, args):
    return subprocess.run([exe] + args, capture_output=True, text=True, timeout=120)


def check_good_run(exe, out, models, slips, points, extra=()):
    if os.path.isdir(out):
        shutil.rmtree(out)
    args = ["--models", models, "--slip", ",".join(str(s) for s in slips),
            "--eps-min", "0.4", "--eps-max", "1.0", "--points", str(points),
            "--diameter", "1.75e-3", "--density", "1.2041", "--viscosity", "1.813e-5",
            "--out", out] + list(extra)
    r = run(exe, args)
    if r.returncode != 0:
        fail("exit %d for %s\n%s%s" % (r.returncode, args, r.stdout, r.stderr))
    with open(os.path.join(out, "drag_table.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    header = ["model", "slip_m_per_s", "gas_fraction", "beta", "k_p", "F"]
    with open(os.path.join(out, "drag_table.csv")) as f:
        if f.readline().strip().split(",") != header:
            fail("CSV header is not " + ",".join(header))
    names = sorted({row["model"] for row in rows})
    n_models = len(names)
    if len(rows) != n_models * len(slips) * points:
        fail("expected %d x %d x %d rows, got %d" % (n_models, len(slips), points, len(rows)))
    for name in names:
        for s in slips:
            sel = [r for r in rows if r["model"] == name and float(r["slip_m_per_s"]) == s]
            if len(sel) != points:
                fail("%s at slip %g: %d rows, expected %d" % (name, s, len(sel), points))
            eps = [float(r["gas_fraction"]) for r in sel]
            if abs(eps[0] - 0.4) > 1e-12 or eps[-1] != 1.0:
                fail("%s: gas fraction runs %g..%g, expected 0.4..1" % (name, eps[0], eps[-1]))
            # eps = 1: beta = 0 for every law (phi = 0) while k_p stays finite.
            if float(sel[-1]["beta"]) != 0.0:
                fail("%s: beta at eps = 1 is %s, expected 0" % (name, sel[-1]["beta"]))
    for r in rows:
        for key in ("beta", "k_p", "F"):
            v = float(r[key])
            if not math.isfinite(v) or v < 0:
                fail("bad %s = %s in %s" % (key, r[key], r))
        # F = K_p / (3 pi mu d eps)
        f = float(r["k_p"]) / (3 * math.pi * 1.813e-5 * 1.75e-3 * float(r["gas_fraction"]))
        if abs(f - float(r["F"])) > 1e-9 * max(f, 1e-300):
            fail("F column inconsistent in %s" % r)
    svg = os.path.join(out, "drag_comparison.svg")
    doc = xml.dom.minidom.parse(svg)  # raises on malformed XML
    panels = [g for g in doc.getElementsByTagName("g") if g.getAttribute("class") == "panel"]
    if len(panels) != len(slips):
        fail("SVG has %d panels, expected %d" % (len(panels), len(slips)))
    lines = doc.getElementsByTagName("polyline")
    drawn = {p.getAttribute("class") for p in lines}
    if drawn != set(names):
        fail("SVG draws %s, expected %s" % (sorted(drawn), names))
    return names


def check_bad(exe, out, args, needle):
    r = run(exe, args + ["--out", out])
    if r.returncode != 2:
        fail("exit %d (expected 2) for %s\n%s" % (r.returncode, args, r.stderr))
    if needle not in r.stderr:
        fail("stderr for %s lacks '%s':\n%s" % (args, needle, r.stderr))


def main():
    exe, out = sys.argv[1], sys.argv[2]
    names = check_good_run(exe, os.path.join(out, "all"), "all", [1.0, 5.0], 61)
    if len(names) != 11:
        fail("'all' gave %d models: %s" % (len(names), names))
    check_good_run(exe, os.path.join(out, "two"), "gidaspow,beetstra", [0.5, 2.0, 8.0], 13,
                   ["--param", "gidaspow.blend=1"])
    bad = os.path.join(out, "bad")
    check_bad(exe, bad, ["--modles", "all"], "not expected: all --modles")  # CLI11's words
    check_bad(exe, bad, ["--modles", "all"], "see 'wurster-drag --help'")
    check_bad(exe, bad, ["--models", "gidaspow,nope"], "unknown drag law 'nope'")
    check_bad(exe, bad, ["--slip", "1,x"], "'x' is not a number")
    check_bad(exe, bad, ["--slip", "-1"], "negative")
    check_bad(exe, bad, ["--points", "1.5"], "--points")
    check_bad(exe, bad, ["--eps-min", "0.9", "--eps-max", "0.5"], "gas-fraction range")
    check_bad(exe, bad, ["--eps-max", "1.2"], "gas-fraction range")
    check_bad(exe, bad, ["--diameter", "0"], "--diameter")
    r = run(exe, ["--points"])  # (check_bad's --out DIR would be taken as the value)
    if r.returncode != 2 or "--points: 1 required" not in r.stderr:
        fail("--points without a value: exit %d, stderr:\n%s" % (r.returncode, r.stderr))
    r = run(exe, ["--list"])
    listed = [l.split(":")[0] for l in r.stdout.splitlines() if l and not l.startswith(" ")]
    if r.returncode != 0 or sorted(listed) != sorted(names):
        fail("--list: exit %d, laws %s, expected %s" % (r.returncode, listed, names))
    check_bad(exe, bad, ["--models", "gidaspow", "--param", "gidaspow.swich=1"],
              "valid parameters")
    check_bad(exe, bad, ["--models", "gidaspow", "--param", "gidaspow.switch_gas_fraction=3"],
              "outside its range")
    if os.path.exists(bad):
        fail("a refused command wrote output")
    print("wurster-drag: CSV rows, SVG XML and option errors OK")


if __name__ == "__main__":
    main()
