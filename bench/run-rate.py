#!/usr/bin/env python3
"""Wall time per simulated second of a whole run, from its run.log progress lines
(`t = T / END s (P %), step N, wall W, ...`, one every few seconds): per block of BLOCK
simulated seconds and over the run. It measures the run users make (a study's run, the
whole base case from its bed) rather than a window of it (bench/run-base-case.sh --window).

    bench/run-rate.py RUN_DIR [--block 1.0] [--csv OUT.csv]

A run continued from a checkpoint (--restart) starts its wall clock again: each attempt's
lines are taken separately and a block spanning two attempts is left out. The wall time is
read as run.log prints it (0.1 s under 100 s, whole seconds under 100 min, 0.1 h above), so
blocks are only as exact as that."""
import argparse
import csv
import math
import os
import re
import sys

LINE = re.compile(r"^t = ([0-9.]+) / ([0-9.]+) s .*?, wall ([^,]+),")


def wall_seconds(text):
    """'5.1 s', '3 min 56 s', '1.7 h' -> seconds."""
    text = text.strip()
    m = re.fullmatch(r"([0-9.]+) s", text)
    if m:
        return float(m.group(1))
    m = re.fullmatch(r"([0-9]+) min ([0-9]+) s", text)
    if m:
        return 60.0 * int(m.group(1)) + int(m.group(2))
    m = re.fullmatch(r"([0-9.]+) h", text)
    if m:
        return 3600.0 * float(m.group(1))
    raise ValueError(f"unreadable wall time '{text}'")


def attempts(log_path):
    """[[(t, wall_s), ...] per attempt], in order."""
    runs, cur, last_wall = [], [], None
    with open(log_path, errors="replace") as f:
        for line in f:
            m = LINE.match(line.strip())
            if not m:
                continue
            t, wall = float(m.group(1)), wall_seconds(m.group(3))
            if last_wall is not None and wall < last_wall:  # a new attempt's clock
                runs.append(cur)
                cur = []
            cur.append((t, wall))
            last_wall = wall
    if cur:
        runs.append(cur)
    return runs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("--block", type=float, default=1.0, help="simulated seconds per block")
    ap.add_argument("--csv", help="write the blocks as CSV too")
    a = ap.parse_args()
    log = os.path.join(a.run_dir, "run.log")
    if not os.path.isfile(log):
        sys.exit(f"run-rate: {log}: no such file (give a run folder)")
    rows = []
    total_sim = total_wall = 0.0
    for lines in attempts(log):
        if len(lines) < 2:
            continue
        total_sim += lines[-1][0] - lines[0][0]
        total_wall += lines[-1][1] - lines[0][1]
        # the line nearest to each block edge within this attempt
        t_lo = lines[0][0]
        edge = math.ceil(t_lo / a.block - 1e-9) * a.block
        prev = min(lines, key=lambda p: abs(p[0] - edge))
        while edge + a.block <= lines[-1][0] + 1e-9:
            nxt = min(lines, key=lambda p: abs(p[0] - (edge + a.block)))
            if nxt[0] > prev[0]:
                rows.append((prev[0], nxt[0], nxt[1] - prev[1], (nxt[1] - prev[1]) / (nxt[0] - prev[0])))
            prev, edge = nxt, edge + a.block
    if total_sim <= 0:
        sys.exit(f"run-rate: {log} has fewer than two progress lines")
    print(f"{a.run_dir}: {total_sim:.3f} s simulated in {total_wall:.0f} s of wall time: "
          f"{total_wall / total_sim:.0f} s per simulated second")
    print("| simulated, s | wall, s | wall s per simulated s |\n|---|---:|---:|")
    for t0, t1, w, r in rows:
        print(f"| {t0:.2f}-{t1:.2f} | {w:.0f} | {r:.0f} |")
    if a.csv:
        with open(a.csv, "w", newline="") as f:
            wr = csv.writer(f)
            wr.writerow(["t0_s", "t1_s", "wall_s", "wall_per_sim_s"])
            wr.writerows(rows)


if __name__ == "__main__":
    main()
