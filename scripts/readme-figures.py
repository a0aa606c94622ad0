#!/usr/bin/env python3
"""The figures the README and docs/ quote, made by this script and checked in CI.

A quoted figure lives between two marks in a markdown file:

    <!-- figures: NAME -->
    ... text this script writes ...
    <!-- /figures: NAME -->

and NAME is one of the generators below. `--write` runs what the figures come from and
rewrites every block in place; `--check` runs the same and fails (exit 1, with a diff)
when a block is not what the current code produces (test docs.readme_figures), so a
number in the README cannot go stale silently. Blocks hold only what is reproducible
(simulation results, counts); wall times vary and are quoted outside the blocks, with
the command that measures them.

    scripts/readme-figures.py --write            # run the quickstart, rewrite the blocks
    scripts/readme-figures.py --check            # the same, compare instead (CI)
    scripts/readme-figures.py --check --run DIR  # take an existing quickstart run + report

Generators:
  quickstart  the README's first command (scripts/quickstart.sh, without install and build):
              `wurster run configs/default.yaml` for its 3 s, then `wurster-analyze analyze`;
              the block is a table of what that run gives.
"""
import argparse
import csv
import difflib
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
FILES = ["README.md"]  # files whose blocks this script owns (relative to ROOT)
BLOCK = re.compile(r"(<!-- figures: ([a-z0-9_-]+) -->\n)(.*?)(<!-- /figures: \2 -->)", re.S)


def sig(x, digits=3):
    """x to `digits` significant digits, as a plain decimal."""
    if x == 0 or not math.isfinite(x):
        return str(x)
    if abs(x) < 1e-3 or abs(x) >= 1e6:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{max(0, digits - 1 - int(math.floor(math.log10(abs(x)))))}f}"


def bound(x):
    """An upper bound on |x| as a power of ten: residuals are round-off, and their last
    digits differ between compilers; their order of magnitude is the claim."""
    x = abs(x)
    if x == 0:
        return "0"
    return f"1e{int(math.floor(math.log10(x))) + 1}"


def run_quickstart(bindir, out):
    run = os.path.join(out, "quickstart")
    cmd = [os.path.join(bindir, "wurster"), "run", os.path.join(ROOT, "configs/default.yaml"),
           "--overwrite", "--output", run]
    print("readme-figures: " + " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    cmd = [os.path.join(bindir, "wurster-analyze"), "analyze", run, "--out",
           os.path.join(run, "report")]
    subprocess.run(cmd, check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    return run


def summary(report):
    rows = {}
    with open(os.path.join(report, "summary.csv")) as f:
        for r in csv.DictReader(f):
            rows[(r["class"], r["quantity"], r["set"])] = r
    return rows


def quickstart_block(run):
    import h5py
    import numpy as np

    s = summary(os.path.join(run, "report"))

    def q(name, field="mean", cls="all", st="all"):
        r = s.get((cls, name, st))
        return float(r[field]) if r else float("nan")

    with h5py.File(os.path.join(run, "particles.h5"), "r") as f:
        off, cnt = int(f["frames/offset"][-1]), int(f["frames/count"][-1])
        t_end = float(f["frames/time"][-1])
        frames = len(f["frames/time"])
        temp = f["particles/temperature"][off:off + cnt]
        liquid = f["particles/liquid_mass"][off:off + cnt]
        diam = f["particles/diameter"][off:off + cnt]
    with open(os.path.join(run, "coating.csv")) as f:
        coat = list(csv.DictReader(f))[-1]
    with open(os.path.join(run, "balances.csv")) as f:
        bal = list(csv.DictReader(f))[-1]
    n_cyc = int(float(s[("all", "cycle_time", "all")]["n"]))
    lines = [
        "| quickstart result | value |",
        "|---|---|",
        f"| pellets, simulated time | {cnt:,} of {sig(1e3 * float(np.mean(diam)), 2)} mm, "
        f"{sig(t_end, 3)} s ({frames} frames) |",
        f"| closed cycles | {n_cyc}, mean {sig(q('cycle_time'))} s (95 % interval "
        f"{sig(q('cycle_time', 'mean_ci_lo'))}-{sig(q('cycle_time', 'mean_ci_hi'))} s), "
        f"RSD {sig(q('cycle_time', 'rsd'), 2)} |",
    ]
    for name, label in (("cycle_time_km", "mean cycle time, Kaplan-Meier (open cycles too)"),
                        ("cycle_time_little", "mean cycle time, Little's law")):
        if ("all", name, "all") in s:
            lines.append(f"| {label} | {sig(q(name))} s ({sig(q(name, 'mean_ci_lo'))}-"
                         f"{sig(q(name, 'mean_ci_hi'))} s) |")
    lines += [
        f"| per cycle: tube, spray zone | {sig(q('residence_tube'))} s, "
        f"{sig(q('spray_time_per_cycle'))} s |",
        f"| pellet temperature at the end | {sig(float(temp.min()), 4)}-"
        f"{sig(float(temp.max()), 4)} K; {int(np.sum(liquid > 0)):,} of {cnt:,} wet |",
        f"| coating at the end | mean {sig(1e9 * float(coat['thickness_mean_m']))} nm, "
        f"thickness CV {sig(float(coat['thickness_cv']), 2)} |",
        f"| balances at the end (residual / throughput) | solvent below "
        f"{bound(float(bal['global_solvent_residual_kg']))} kg of "
        f"{sig(float(bal['solvent_deposited_kg']))} kg deposited; energy below "
        f"{bound(float(bal['global_energy_residual_J']))} J of "
        f"{sig(float(bal['inlet_enthalpy_J']))} J in |",
    ]
    return "\n".join(lines) + "\n"


GENERATORS = {"quickstart": quickstart_block}
IMAGE = re.compile(r"!\[[^\]]*\]\(([^)]+)\)")
PLOTS = ("ctd", "pellets", "gas")  # the quickstart's plots the README shows


def write_plots(run):
    """The README's pictures of the quickstart, drawn by the Python package (wurster-plots)
    from that run: docs/figures/quickstart-NAME.png. Pictures are not compared in --check
    (matplotlib's pixels vary between versions); the numbers they show are in the blocks."""
    sys.path.insert(0, os.path.join(ROOT, "python"))
    from wurster.plots import make_all

    out = os.path.join(ROOT, "docs", "figures")
    os.makedirs(out, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="readme-plots-") as tmp:
        made = make_all(run, os.path.join(run, "report"), tmp)
        for name in PLOTS:
            if name in made:
                shutil.move(made[name], os.path.join(out, f"quickstart-{name}.png"))
                print(f"readme-figures: docs/figures/quickstart-{name}.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--write", action="store_true", help="rewrite the blocks")
    mode.add_argument("--check", action="store_true", help="fail when a block is stale")
    ap.add_argument("--run", help="an existing quickstart run directory (with report/)")
    ap.add_argument("--bin", default=os.environ.get("WURSTER_BIN", os.path.join(ROOT, "build", "bin")),
                    help="where wurster and wurster-analyze are (default $WURSTER_BIN, else build/bin)")
    a = ap.parse_args()

    texts = {}
    wanted = set()
    for rel in FILES:
        with open(os.path.join(ROOT, rel)) as f:
            texts[rel] = f.read()
        wanted |= {m.group(2) for m in BLOCK.finditer(texts[rel])}
    unknown = wanted - set(GENERATORS)
    if unknown:
        sys.exit(f"readme-figures: unknown block(s) {sorted(unknown)}; known: {sorted(GENERATORS)}")
    if not wanted:
        sys.exit("readme-figures: no figures blocks found in " + ", ".join(FILES))

    with tempfile.TemporaryDirectory(prefix="readme-figures-") as tmp:
        run = a.run or run_quickstart(a.bin, tmp)
        made = {name: GENERATORS[name](run) for name in sorted(wanted)}
        if a.write:
            write_plots(run)
    missing = [p for rel, text in texts.items() for p in IMAGE.findall(text)
               if not p.startswith("http") and not os.path.exists(os.path.join(ROOT, p))]
    if missing:
        print(f"readme-figures: images named but missing: {missing}", file=sys.stderr)
        return 1

    stale = 0
    for rel, text in texts.items():
        def repl(m):
            return m.group(1) + made[m.group(2)] + m.group(4)
        new = BLOCK.sub(repl, text)
        if new == text:
            print(f"readme-figures: {rel}: every block is current")
            continue
        if a.write:
            tmpf = os.path.join(ROOT, rel + ".tmp")
            with open(tmpf, "w") as f:
                f.write(new)
            os.replace(tmpf, os.path.join(ROOT, rel))
            print(f"readme-figures: {rel}: blocks rewritten")
        else:
            stale += 1
            sys.stdout.writelines(difflib.unified_diff(
                text.splitlines(True), new.splitlines(True), rel, rel + " (current code)"))
    if stale:
        print("readme-figures: the figures above are not what the current code produces; "
              "run scripts/readme-figures.py --write and commit the result", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
