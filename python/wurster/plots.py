"""The report's figures with matplotlib, from a run directory and its wurster-analyze report.

    wurster-plots RUN_DIR [--report REPORT_DIR] [--out DIR] [--frame K]

writes ctd.png, residence.png, spray.png, coating.png, pellets.png and gas.png (those whose
inputs exist) into DIR (default RUN_DIR/plots). Every function takes a matplotlib Axes or
Figure-less call and returns the Figure, so they can be used from a notebook too. The
report CSVs: summary.csv (per class and quantity: n, mean, std, bootstrap intervals),
histograms.csv (per class, quantity and set: bins and counts) and ctd_km.csv (per class: the
Kaplan-Meier cycle-time survival with its band), written by wurster-analyze."""
import argparse
import math
import os
import sys

import numpy as np

from .run import _read_csv, load_run

__all__ = ["plot_ctd", "plot_residence", "plot_spray", "plot_coating", "plot_pellets",
           "plot_gas", "make_all", "main"]

REGIONS = (("residence_horizontal_transport", "horizontal\ntransport"), ("residence_tube", "tube"),
           ("residence_fountain", "fountain"), ("residence_downbed", "downbed"),
           ("spray_time_per_cycle", "spray zone"))


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _rows(table, **match):
    n = len(next(iter(table.values())))
    keep = np.ones(n, dtype=bool)
    for k, v in match.items():
        keep &= table[k] == v
    return {k: v[keep] for k, v in table.items()}


def _classes(table):
    return [c for c in dict.fromkeys(table["class"].tolist())]


def _class_label(c):
    return "all pellets" if c == "all" else f"class {c}"


def plot_ctd(report):
    """Cycle-time distribution per size class. Left: the closed cycles as a density, with
    their mean (dashed) and its bootstrap interval (band). Right, when the report has
    ctd_km.csv: the Kaplan-Meier survival S(t) (the fraction of cycles still open after t,
    open cycles censored) with its pointwise 95 % Greenwood band, and the mean cycle time
    of the three estimators (closed cycles, Kaplan-Meier, Little's law) with intervals."""
    plt = _plt()
    hist = _read_csv(os.path.join(report, "histograms.csv"))
    summ = _read_csv(os.path.join(report, "summary.csv"))
    km = _read_csv(os.path.join(report, "ctd_km.csv"))
    if km:
        fig, (ax, axk) = plt.subplots(1, 2, figsize=(10.4, 4.0), constrained_layout=True)
    else:
        fig, ax = plt.subplots(figsize=(6.4, 4.0), constrained_layout=True)
    colours = {}
    for c in _classes(hist):
        h = _rows(hist, quantity="cycle_time", set="all")
        h = _rows(h, **{"class": c})
        if len(h["count"]) == 0:
            continue
        w = h["bin_hi"] - h["bin_lo"]
        total = h["count"].sum()
        dens = h["count"] / (total * w) if total > 0 else h["count"]
        edges = np.append(h["bin_lo"], h["bin_hi"][-1])
        line = ax.stairs(dens, edges, label=f"{_class_label(c)} (n = {int(total)})")
        colours[c] = line.get_edgecolor()
        s = _rows(_rows(summ, quantity="cycle_time", set="all"), **{"class": c})
        if len(s["mean"]):
            ax.axvline(s["mean"][0], color=colours[c], ls="--", lw=1)
            ax.axvspan(s["mean_ci_lo"][0], s["mean_ci_hi"][0], color=colours[c], alpha=0.12)
    ax.set_xlabel("cycle time [s]")
    ax.set_ylabel("probability density [1/s]")
    ax.set_title("Closed cycles (dashed: mean, band: 95 % interval)", fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_ylim(bottom=0)
    if km:
        for c in _classes(km):
            k = _rows(km, **{"class": c})
            col = colours.get(c)
            line, = axk.step(k["t_s"], k["survival"], where="post", color=col, lw=1.5)
            col = line.get_color()
            axk.fill_between(k["t_s"], k["lo"], k["hi"], step="post", color=col, alpha=0.2, lw=0)
            parts = []
            for q, name in (("cycle_time", "closed"), ("cycle_time_km", "KM"),
                            ("cycle_time_little", "Little")):
                r = _rows(_rows(summ, quantity=q, set="all"), **{"class": c})
                if len(r["mean"]) and np.isfinite(r["mean"][0]):
                    parts.append(f"{name} {r['mean'][0]:.3g} [{r['mean_ci_lo'][0]:.3g}, "
                                 f"{r['mean_ci_hi'][0]:.3g}]")
            open_n = int(k["censored"].sum())
            line.set_label(f"{_class_label(c)}: {open_n} of {int(k['at_risk'][0])} open; "
                           "mean (s)\n" + "\n".join(parts))
        axk.set_xlabel("cycle time [s]")
        axk.set_ylabel("S(t): fraction of cycles longer than t")
        axk.set_ylim(0, 1.02)
        axk.set_xlim(left=0)
        axk.set_title("Kaplan-Meier, open cycles censored (band: pointwise 95 %)", fontsize=10)
        if len(km["t_s"]):
            axk.legend(loc="best", fontsize=7)
        else:
            axk.text(0.5, 0.5, "no cycle started in the steady window", ha="center",
                     transform=axk.transAxes)
    return fig


def plot_residence(report):
    """Mean residence time per cycle in each region, per size class, with 95 % intervals."""
    plt = _plt()
    summ = _read_csv(os.path.join(report, "summary.csv"))
    classes = _classes(summ)
    fig, ax = plt.subplots(figsize=(6.4, 4.0), constrained_layout=True)
    width = 0.8 / max(len(classes), 1)
    for j, c in enumerate(classes):
        means, lo, hi = [], [], []
        for q, _ in REGIONS:
            s = _rows(_rows(summ, quantity=q, set="all"), **{"class": c})
            m = s["mean"][0] if len(s["mean"]) else np.nan
            means.append(m)
            lo.append(m - s["mean_ci_lo"][0] if len(s["mean"]) else 0)
            hi.append(s["mean_ci_hi"][0] - m if len(s["mean"]) else 0)
        x = np.arange(len(REGIONS)) + (j - (len(classes) - 1) / 2) * width
        ax.bar(x, means, width, yerr=[lo, hi], capsize=3, label=_class_label(c))
    ax.set_xticks(np.arange(len(REGIONS)), [r[1] for r in REGIONS], fontsize=9)
    ax.set_ylabel("mean time per cycle [s]")
    ax.set_title("Residence per region and cycle")
    ax.legend(fontsize=8)
    return fig


def plot_spray(report):
    """Spray zone: residence per pass and entrance distance (the distance from the nozzle at
    which a pellet enters the cone), per size class, as densities."""
    plt = _plt()
    hist = _read_csv(os.path.join(report, "histograms.csv"))
    fig, axes = plt.subplots(1, 2, figsize=(8.8, 3.6), constrained_layout=True)
    for ax, (q, xl, scale) in zip(axes, (("spray_residence", "residence per pass [ms]", 1e3),
                                         ("entrance_distance", "entrance distance [mm]", 1e3))):
        for c in _classes(hist):
            h = _rows(_rows(hist, quantity=q, set="all"), **{"class": c})
            if len(h["count"]) == 0 or h["count"].sum() == 0:
                continue
            w = (h["bin_hi"] - h["bin_lo"]) * scale
            edges = np.append(h["bin_lo"], h["bin_hi"][-1]) * scale
            ax.stairs(h["count"] / (h["count"].sum() * w), edges,
                      label=f"{_class_label(c)} (n = {int(h['count'].sum())})")
        ax.set_xlabel(xl)
        ax.set_ylabel(f"density [1/{xl.split('[')[1][:-1]}]")
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=8)
    fig.suptitle("Spray zone")
    return fig


def _classes_of(d, run):
    thr = run.config.get("drying", {}).get("coating", {}).get("size_threshold", None)
    one_size = np.ptp(d) <= 1e-9 * np.max(d)
    if thr is None or not np.isfinite(thr) or thr <= 0 or one_size:
        sizes = np.unique(np.round(d, 9))
        return {f"d = {s * 1e3:.2f} mm": np.isclose(d, s) for s in sizes} if len(sizes) <= 4 else {"all": np.ones(len(d), bool)}
    return {f"d < {thr * 1e3:.2f} mm": d < thr, f"d >= {thr * 1e3:.2f} mm": d >= thr}


def plot_coating(run, frame=-1):
    """Distribution of the dry coating thickness (coating mass / (rho_polymer pi d^2)) per
    size class at one frame, with each class's mean and coefficient of variation."""
    plt = _plt()
    p = run.particles(frame, ["diameter", "coating_mass"])
    rho = float(run.config.get("drying", {}).get("film", {}).get("polymer_density", 1300.0))
    d = p["diameter"]
    l = p["coating_mass"] / (rho * math.pi * d * d) * 1e9  # nm
    fig, ax = plt.subplots(figsize=(6.4, 4.0), constrained_layout=True)
    hi = max(float(np.percentile(l, 99.5)), 1e-9)
    bins = np.linspace(0, hi, 40)
    for name, sel in _classes_of(d, run).items():
        if not sel.any():
            continue
        x = l[sel]
        cv = x.std() / x.mean() if x.mean() > 0 else float("nan")
        ax.hist(x, bins=bins, histtype="step", lw=1.5,
                label=f"{name}: mean {x.mean():.3g} nm, CV {cv:.2f}, "
                      f"{int(np.sum(x <= 0))} of {sel.sum()} uncoated")
    t = run.frames["time"][frame]
    ax.set_yscale("log")
    ax.set_xlabel("dry coating thickness [nm]")
    ax.set_ylabel("pellets (log scale)")
    ax.set_title(f"Coating thickness at t = {t:.2f} s")
    ax.legend(fontsize=8)
    return fig


def plot_pellets(run):
    """Pellet temperature and moisture (liquid mass per pellet) over time: median and the
    5-95 % band over the pellets of each frame."""
    plt = _plt()
    need = [f for f in ("temperature", "liquid_mass") if f in run.particle_fields]
    if not need:
        raise ValueError("the run has no pellet temperature or liquid (drying off)")
    t = run.frames["time"]
    stats = {f: np.empty((len(t), 4)) for f in need}
    for k in range(len(t)):
        p = run.particles(k, need)
        for f in need:
            stats[f][k, :3] = np.percentile(p[f], [5, 50, 95])
            stats[f][k, 3] = p[f].mean()
    fig, axes = plt.subplots(len(need), 1, figsize=(6.4, 2.6 * len(need)), sharex=True,
                             constrained_layout=True, squeeze=False)
    labels = {"temperature": ("pellet temperature [degC]", lambda v: v - 273.15),
              "liquid_mass": ("liquid per pellet [ug]", lambda v: v * 1e9)}
    for ax, f in zip(axes[:, 0], need):
        lab, conv = labels[f]
        s = conv(stats[f])
        ax.fill_between(t, s[:, 0], s[:, 2], alpha=0.3, label="5-95 %")
        ax.plot(t, s[:, 1], label="median")
        ax.plot(t, s[:, 3], ls="--", label="mean")
        ax.set_ylabel(lab)
        ax.legend(fontsize=8, loc="best")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle("Pellets over time")
    return fig


def plot_gas(run, frame=-1):
    """Gas temperature and vertical gas velocity in the axial plane y = 0 (the cell row
    nearest to it) at one output frame; solid cells blank."""
    plt = _plt()
    x, y, z = run.cell_centres()
    j = int(np.argmin(np.abs(y)))
    g = run.gas(frame, [f for f in ("temperature", "velocity") if f in run.gas_fields])
    blocked = run.grid["blocked"]
    if blocked is None and "velocity" in g:
        # Runs written before gas.h5 had /blocked: a solid cell's gas velocity is exactly 0.
        blocked = np.all(g["velocity"] == 0.0, axis=-1)
    panels = []
    if "temperature" in g:
        panels.append(("gas temperature [degC]", g["temperature"][:, j, :] - 273.15, "inferno"))
    if "velocity" in g:
        panels.append(("vertical gas velocity [m/s]", g["velocity"][:, j, :, 2], "coolwarm"))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 5.2),
                             constrained_layout=True, squeeze=False)
    ext = [1e3 * (x[0] - run.grid["spacing"][0] / 2), 1e3 * (x[-1] + run.grid["spacing"][0] / 2),
           1e3 * (z[0] - run.grid["spacing"][2] / 2), 1e3 * (z[-1] + run.grid["spacing"][2] / 2)]
    for ax, (lab, v, cmap) in zip(axes[0], panels):
        v = np.ma.masked_array(v, mask=blocked[:, j, :] if blocked is not None else None)
        kw = {}
        if cmap == "coolwarm":
            m = float(np.nanmax(np.abs(v))) or 1.0
            kw = {"vmin": -m, "vmax": m}
        im = ax.imshow(v, origin="lower", extent=ext, cmap=cmap, aspect="equal", **kw)
        fig.colorbar(im, ax=ax, label=lab, shrink=0.85)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("z [mm]")
    t = run.gas_times[frame] if hasattr(run, "gas_times") else run.frames["time"][frame]
    fig.suptitle(f"Gas in the plane y = {1e3 * y[j]:.1f} mm at t = {t:.2f} s")
    return fig


def make_all(run_dir, report=None, out=None, frame=-1):
    """Writes every figure whose inputs exist; returns {name: path}."""
    run = load_run(run_dir)
    report = report or os.path.join(run.path, "report")
    out = out or os.path.join(run.path, "plots")
    os.makedirs(out, exist_ok=True)
    jobs = []
    if os.path.exists(os.path.join(report, "summary.csv")):
        jobs += [("ctd", lambda: plot_ctd(report)), ("residence", lambda: plot_residence(report)),
                 ("spray", lambda: plot_spray(report))]
    if "coating_mass" in run.particle_fields:
        jobs.append(("coating", lambda: plot_coating(run, frame)))
    if "temperature" in run.particle_fields:
        jobs.append(("pellets", lambda: plot_pellets(run)))
    if run.grid is not None:
        jobs.append(("gas", lambda: plot_gas(run, frame)))
    plt = _plt()
    written = {}
    for i, (name, make) in enumerate(jobs):
        print(f"[wurster-plots] {i + 1}/{len(jobs)} {name}.png", file=sys.stderr)
        fig = make()
        path = os.path.join(out, f"{name}.png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written[name] = path
    return written


def main(argv=None):
    ap = argparse.ArgumentParser(prog="wurster-plots", description=__doc__.split("\n\n")[0])
    ap.add_argument("run_dir")
    ap.add_argument("--report", help="wurster-analyze report directory (default RUN_DIR/report)")
    ap.add_argument("--out", help="output directory (default RUN_DIR/plots)")
    ap.add_argument("--frame", type=int, default=-1, help="frame for the coating and gas plots")
    a = ap.parse_args(argv)
    try:
        for name, path in make_all(a.run_dir, a.report, a.out, a.frame).items():
            print(path)
    except (ValueError, KeyError, IndexError, OSError) as e:
        print(f"wurster-plots: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
