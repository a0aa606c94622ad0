#!/usr/bin/env python3
"""The scaling model of docs/scaling.md: time per DEM step on P ranks from the numbers that
run-rank-scaling.sh measures on 1 and 2 ranks, to 64 ranks, strong (fixed beds of 48k and
192k pellets) and weak (48k pellets per rank), with slabs (what the code does) and with
recursive bisection (not built), on three networks. The formulas and their assumptions
are in docs/scaling.md; this script only evaluates them.

  dem-node/bench/rank-model.py RANK_SCALING_CSV [--kappa K] [--c-us C]

From the CSV: c = CPU seconds per particle-step on 1 rank (per size; --c-us overrides it),
the ghost fraction at 2 ranks (checks the geometric formula below), the bytes per ghost
per step, and kappa, the extra CPU of a ghost relative to an owned pellet's step: the
2-rank CPU outside the halo less the 1-rank CPU, per ghost-step, averaged over the sizes
(--kappa overrides it; on a loaded machine it is noisy, docs/scaling.md).
"""
import argparse
import csv
import math

# The beds (run-rank-scaling.sh): the STREA-1 cylinder, R = 57 mm; 1.749 mm pellets.
R, D = 57e-3, 1.749e-3
PHI = 0.6                      # solids fraction of a settled bed (assumed, random packing)
VP = math.pi * D ** 3 / 6      # pellet volume
BEDS = {"48k": 47515, "192k": 190060}
W = {"per_particle": D + 2 * 1.375e-3,   # ghost cutoff: d + 2 h_max (base.yaml's cap)
     "uniform": D + 5e-4}                # d + skin
ROW, FLAG = 72, 1              # bytes per ghost per step (x, v, w), flag byte per message
REC = 168                      # bytes per particle record at a build (migrant or ghost)
HIST = 4096 * 8                # the balance's histogram, reduced at every build
# The halo's own CPU (packing, unpacking, the records' sorting and the solver's adopt),
# measured in the 192k 2-rank run of docs/scaling.md (ranks.csv: step_cpu_s / (steps x
# ghosts), build_cpu_s / (builds x (owned + ghosts)); a loaded machine, and MPI's polling
# while waiting is in them, so upper bounds): per ghost per step, per particle per build.
SIGMA_REFRESH = 156e-9
SIGMA_BUILD = 1.34e-6
NETS = {  # MPI latency per message (s), bandwidth (B/s): assumed typical figures
    "shared memory (one node)": (0.5e-6, 5e9),
    "InfiniBand HDR": (1.5e-6, 20e9),
    "10 GbE TCP": (30e-6, 1.1e9),
}


def height(n):
    return n * VP / PHI / (math.pi * R * R)


def slab_ghosts(n, p, w):
    """Ghosts per owned pellet of the most loaded slab. The code cuts the longest axis: a
    diameter while the bed is wider than deep (2 R > H), then slabs across the cylinder,
    the centre one of equal count pi R / (2 P) thick with ghosts from w on each side (one
    side for P = 2); else the height, slabs H / P thick. A slab thinner than w takes its
    ghosts from several slabs: still w of bed on each side."""
    if p == 1:
        return 0.0
    sides = 1 if p == 2 else 2
    h = height(n)
    if 2 * R >= h:
        return sides * w * 2 * R * h / (n * VP / PHI / p)
    return sides * w * p / h


def rcb_ghosts(n, p, w):
    """Recursive bisection (not built): halve the longest side of the block until P blocks
    of equal count; the most loaded (interior) block has a shell of w on each face that
    was cut (one face for a side cut once)."""
    h = height(n)
    sides, cuts = [2 * R, 2 * R, h], [0, 0, 0]
    k = p
    while k > 1:
        i = max(range(3), key=lambda j: sides[j])
        sides[i] /= 2
        cuts[i] += 1
        k //= 2
    grown = [s + w * min(cut, 2) for s, cut in zip(sides, cuts)]
    return grown[0] * grown[1] * grown[2] / (sides[0] * sides[1] * sides[2]) - 1.0


def step_time(n_rank, g, p, c, kappa, net, neighbours, builds_per_step):
    alpha, beta = net
    compute = c * n_rank * (1 + kappa * g)
    msgs = (p - 1) if neighbours is None else min(p - 1, neighbours)
    refresh = msgs * alpha + (ROW * g * n_rank + FLAG * msgs) / beta + SIGMA_REFRESH * g * n_rank
    build = (2 * msgs + 2 * math.ceil(math.log2(max(p, 2)))) * alpha + \
        (REC * g * n_rank + HIST * math.log2(max(p, 2))) / beta + \
        SIGMA_BUILD * n_rank * (1 + g)
    return compute + (refresh + builds_per_step * build if p > 1 else 0.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv")
    ap.add_argument("--kappa", type=float, default=None)
    ap.add_argument("--c-us", type=float, default=None)
    ap.add_argument("--skin", choices=sorted(W), default="per_particle")
    ap.add_argument("--builds-per-step", type=float, default=0.05,
                    help="neighbour builds per step (0.05: the base case's 3.45 per coupling "
                    "step of 71, docs/performance.md; ~0 in a settled bed)")
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.csv)))
    c_of, kappas = {}, []
    for size in BEDS:
        one = [float(r["cpu_us_per_particle_step"]) for r in rows
               if r["size"] == size and r["ranks"] == "1"]
        if one:
            c_of[size] = min(one) * 1e-6
        two = [r for r in rows if r["size"] == size and r["ranks"] == "2"]
        for r in two:
            if one:
                cpu2 = float(r["cpu_us_per_particle_step"]) * (1 - float(r["halo_cpu_share"]))
                k = (cpu2 - min(one)) / (min(one) * float(r["ghosts_per_owned"]))
                kappas.append(k)
                print(f"{size}, 2 ranks: kappa measured {k:.2f} (CPU per particle-step outside "
                      f"the halo {cpu2:.3f} us against {min(one):.3f} us on 1 rank)")
            print(f"{size}, 2 ranks: ghosts/owned measured {float(r['ghosts_per_owned']):.4f}, "
                  f"model {slab_ghosts(BEDS[size], 2, W[a.skin]):.4f}; refresh bytes/step/rank "
                  f"{r['step_bytes_per_rank']} = {ROW} x ghosts sent + {FLAG}")
    if a.kappa is None:
        a.kappa = round(sum(kappas) / len(kappas), 2) if kappas else 0.5
    if a.c_us is not None:
        c_of = {s: a.c_us * 1e-6 for s in BEDS}
    w = W[a.skin]
    print(f"\nc (CPU s per particle-step, 1 rank): "
          + ", ".join(f"{s} {c * 1e6:.3f} us" for s, c in c_of.items())
          + f"; kappa {a.kappa}; cutoff w {w * 1e3:.2f} mm; {a.builds_per_step} builds/step")
    ps = [1, 2, 4, 8, 16, 32, 64]
    for mode in ("strong", "weak"):
        for size in ([s for s in BEDS if s in c_of] if mode == "strong" else ["48k"]):
            if size not in c_of:
                continue
            c = c_of[size]
            what = "T1 / (P TP)" if mode == "strong" else "T1 / TP"
            bed = size if mode == "strong" else "48k per rank"
            print(f"\n{mode} scaling, {bed}: efficiency {what} (ghosts per owned pellet)")
            print("| decomposition | network | " + " | ".join(f"P={p}" for p in ps) + " |")
            print("|---|---|" + "---|" * len(ps))
            for dec in ("slabs, all-to-all", "bisection, neighbours"):
                for name, net in NETS.items():
                    cells = []
                    for p in ps:
                        n_total = BEDS[size] if mode == "strong" else BEDS["48k"] * p
                        n_rank = n_total / p
                        g = (slab_ghosts if dec.startswith("slabs") else rcb_ghosts)(
                            n_total, p, w)
                        nb = None if dec.startswith("slabs") else 26
                        t1 = c * n_rank if mode == "weak" else c * n_total
                        tp = step_time(n_rank, g, p, c, a.kappa, net, nb, a.builds_per_step)
                        cells.append(f"{t1 / (p * tp if mode == 'strong' else tp):.2f} ({g:.2f})")
                    print(f"| {dec} | {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
