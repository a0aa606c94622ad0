"""The plots of a study's comparison (`wurster study`, docs/studies.md), with matplotlib.

    python3 -m wurster.study STUDY_OUT [--out DIR] [--title TEXT]

reads STUDY_OUT/comparison.csv (one row per run and size class, written by wurster study)
and writes into DIR (default STUDY_OUT/plots):

- cycle_time.png: mean cycle time per run and class from the closed cycles, and from the
  censoring-aware (Kaplan-Meier) and flow (Little's law) estimators where the table has
  them, each with its interval; the CTD RSD beside it;
- residence.png: mean residence per visit in each region (horizontal transport, tube,
  fountain, downbed) per run and class, and the tube's share of the cycle;
- spray.png: spray-zone residence per pass and entrance distance per run and class;
- growth.png: the coating-growth ratios between size classes (model, pass-weighted,
  deposited), only when the table has more than one class.

A cell left empty in the table (the analysis did not report the quantity) is left out of
the plot; a panel with nothing to show says so."""
import argparse
import csv
import math
import os
import sys

__all__ = ["read_comparison", "plot_cycle_time", "plot_residence", "plot_spray", "plot_growth",
           "make_all", "main"]

REGIONS = (("residence_horizontal_transport", "horizontal transport"), ("residence_tube", "tube"),
           ("residence_fountain", "fountain"), ("residence_downbed", "downbed"))


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _num(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v


def read_comparison(path):
    """The rows of comparison.csv as dicts (numbers as floats, empty cells as nan, the
    text columns run, class, status, revision as strings)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    text = {"run", "class", "status", "revision", "seed"}
    return [{k: (v if k in text else _num(v)) for k, v in r.items()} for r in rows]


def _label(r):
    return r["run"] if r["class"] == "all" else f"{r['run']}\n{r['class']}"


def _interval(r, stem, unit):
    m = r.get(stem + unit, math.nan)
    lo = r.get(stem + "_lo" + unit, math.nan)
    hi = r.get(stem + "_hi" + unit, math.nan)
    if math.isnan(m):
        return m, (0.0, 0.0)
    err = (m - lo if not math.isnan(lo) else 0.0, hi - m if not math.isnan(hi) else 0.0)
    return m, err


def _series(ax, rows, series, ylabel):
    """Markers with error bars: one group per row, one offset marker per series
    (stem, unit, label). Returns how many points were drawn."""
    n = len(series)
    drawn = 0
    for k, (stem, unit, label) in enumerate(series):
        xs, ys, lo, hi = [], [], [], []
        for i, r in enumerate(rows):
            m, (el, eh) = _interval(r, stem, unit)
            if math.isnan(m):
                continue
            xs.append(i + (k - (n - 1) / 2) * 0.8 / max(n, 1))
            ys.append(m)
            lo.append(el)
            hi.append(eh)
        if xs:
            ax.errorbar(xs, ys, yerr=[lo, hi], fmt="o", capsize=3, label=label)
            drawn += len(xs)
    ax.set_xticks(range(len(rows)))
    ax.set_xticklabels([_label(r) for r in rows], rotation=30, ha="right", fontsize=8)
    ax.set_xlim(-0.5, len(rows) - 0.5)
    ax.set_ylabel(ylabel)
    ax.grid(axis="y", alpha=0.3)
    if drawn:
        ax.legend(fontsize=7, ncol=min(n, 4), loc="upper center", bbox_to_anchor=(0.5, -0.25))
    else:
        ax.text(0.5, 0.5, "no values in the table (too few cycles?)", ha="center",
                va="center", transform=ax.transAxes)
    return drawn


def plot_cycle_time(rows, title=""):
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    _series(a, rows, [("cycle_time", "_s", "closed cycles"),
                      ("cycle_time_km", "_s", "Kaplan-Meier (open cycles too)"),
                      ("cycle_time_little", "_s", "Little's law (flows)")], "mean cycle time [s]")
    a.set_title("Mean cycle time (bars: intervals)")
    _series(b, rows, [("ctd_rsd", "", "CTD RSD")], "relative standard deviation")
    b.set_title("Cycle-time distribution RSD")
    if title:
        fig.suptitle(title)
    return fig


def plot_residence(rows, title=""):
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True,
                               gridspec_kw={"width_ratios": [2, 1]})
    series = [(stem, "_s", name) for stem, name in REGIONS]
    series += [(stem + "_little", "_s", name + " (Little)") for stem, name in REGIONS
               if any(not math.isnan(r.get(stem + "_little_s", math.nan)) for r in rows)]
    _series(a, rows, series, "mean residence per visit [s]")
    a.set_title("Residence per region")
    _series(b, rows, [("tube_fraction", "", "tube share of the cycle")], "fraction of the cycle")
    b.set_title("Tube share of the cycle")
    if title:
        fig.suptitle(title)
    return fig


def plot_spray(rows, title=""):
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2), constrained_layout=True)
    _series(a, rows, [("spray_residence", "_s", "per pass")], "spray-zone residence [s]")
    a.set_title("Spray-zone residence per pass")
    _series(b, rows, [("entrance_distance", "_mm", "nozzle to cone entry")],
            "entrance distance [mm]")
    b.set_title("Entrance distance")
    if title:
        fig.suptitle(title)
    return fig


def plot_growth(rows, title=""):
    plt = _plt()
    classes = [r for r in rows if r["class"] != "all"]
    fig, ax = plt.subplots(figsize=(7, 4.2), constrained_layout=True)
    drawn = 0
    names = (("growth_ratio_model", "growth model"), ("growth_ratio_pass_weighted", "pass-weighted"),
             ("growth_ratio_measured", "deposited coating"))
    for k, (col, label) in enumerate(names):
        xs = [i + (k - 1) * 0.25 for i, r in enumerate(classes) if not math.isnan(r.get(col, math.nan))]
        ys = [r[col] for r in classes if not math.isnan(r.get(col, math.nan))]
        if xs:
            ax.bar(xs, ys, width=0.25, label=label)
            drawn += len(xs)
    ax.set_xticks(range(len(classes)))
    ax.set_xticklabels([_label(r) for r in classes], rotation=30, ha="right", fontsize=8)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_ylabel("growth ratio to the smallest class")
    ax.set_title("Coating growth per size class" + (f" - {title}" if title else ""))
    if drawn:
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no growth ratios in the table", ha="center", va="center",
                transform=ax.transAxes)
    return fig


def make_all(study_out, out=None, title=None):
    """Writes the study's figures; returns their paths."""
    rows = read_comparison(os.path.join(study_out, "comparison.csv"))
    out = out or os.path.join(study_out, "plots")
    os.makedirs(out, exist_ok=True)
    title = title or os.path.basename(os.path.normpath(study_out))
    figs = {"cycle_time.png": plot_cycle_time(rows, title),
            "residence.png": plot_residence(rows, title),
            "spray.png": plot_spray(rows, title)}
    if any(r["class"] != "all" for r in rows):
        figs["growth.png"] = plot_growth(rows, title)
    plt = _plt()
    paths = []
    for name, fig in figs.items():
        path = os.path.join(out, name)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m wurster.study",
                                description="plots of a wurster study's comparison.csv")
    p.add_argument("study_out", help="the study's output folder (holds comparison.csv)")
    p.add_argument("--out", help="folder for the PNG files (default STUDY_OUT/plots)")
    p.add_argument("--title", help="the figures' title (default: the folder's name)")
    a = p.parse_args(argv)
    try:
        for path in make_all(a.study_out, a.out, a.title):
            print(path)
    except (OSError, KeyError, ValueError) as e:
        print(f"wurster.study: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
