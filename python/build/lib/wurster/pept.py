"""Particle trajectories to and from the PEPT location convention.

The convention of the `pept` library (University of Birmingham Positron Imaging Centre)
and of wurster-analyze's PEPT reader: one row per location, columns t [ms], x, y, z [mm],
error [mm], and a `label` per tracer when a file holds several (pept's trajectory
separation writes it). Wurster runs use s and m; these functions convert."""
import numpy as np

__all__ = ["to_pept", "from_pept", "PEPT_COLUMNS"]

PEPT_COLUMNS = ("t", "x", "y", "z", "error", "label")


def to_pept(run, path=None, ids=None, error_mm=0.0, stride=1):
    """Locations of the particles `ids` (default: all) of a run in the PEPT convention:
    an array [n, 6] of t [ms], x, y, z [mm], error [mm], label (the particle id), rows in
    time order. Written as CSV with a header when `path` is given (wurster-analyze and
    pept read it back). `stride` keeps every stride-th frame."""
    if stride < 1:
        raise ValueError(f"stride {stride}: must be >= 1")
    times, pid, pos = run.trajectories("position", ids)
    rows = []
    for k in range(0, len(times), stride):
        present = ~np.isnan(pos[k, :, 0])
        n = int(present.sum())
        if n == 0:
            continue
        block = np.empty((n, 6))
        block[:, 0] = times[k] * 1e3
        block[:, 1:4] = pos[k, present] * 1e3
        block[:, 4] = error_mm
        block[:, 5] = pid[present]
        rows.append(block)
    out = np.concatenate(rows) if rows else np.empty((0, 6))
    if path is not None:
        np.savetxt(path, out, delimiter=",", header=",".join(PEPT_COLUMNS), comments="",
                   fmt=["%.6f", "%.6f", "%.6f", "%.6f", "%.6f", "%d"])
    return out


def _as_table(source):
    """(array [n, m], column names) from a file path, an array, or a pept PointData-like
    object (anything with `.points` and `.columns`)."""
    if hasattr(source, "points") and hasattr(source, "columns"):
        return np.asarray(source.points, dtype=float), [str(c) for c in source.columns]
    if isinstance(source, np.ndarray):
        cols = list(PEPT_COLUMNS[:source.shape[1]]) if source.ndim == 2 else []
        return np.asarray(source, dtype=float), cols
    with open(source) as f:
        lines = [ln for ln in f if ln.strip() and not ln.lstrip().startswith(("#", "%"))]
    if not lines:
        raise ValueError(f"{source}: no data lines")
    delim = "," if "," in lines[-1] else None
    first = [c.strip() for c in (lines[0].split(delim) if delim else lines[0].split())]
    try:
        [float(c) for c in first]
        names, body = list(PEPT_COLUMNS[:len(first)]), lines
    except ValueError:
        names, body = [c.lower() for c in first], lines[1:]
    data = np.array([[float(c) for c in (ln.split(delim) if delim else ln.split())] for ln in body])
    if data.ndim != 2 or data.shape[0] == 0:
        raise ValueError(f"{source}: no numeric rows after the header")
    return data, names


def from_pept(source):
    """Reads PEPT locations (a CSV/whitespace file with or without a header, an array in
    the column order t x y z error label, or a pept PointData) into one trajectory per
    label: {label: {"t": s [n], "position": m [n, 3], "error": m [n]}} in time order. Without
    a label column every row is one tracer (label 0). Header names are used when present
    (columns t, x, y, z, error, label in any order)."""
    data, names = _as_table(source)
    idx = {n: j for j, n in enumerate(names)}
    for need in ("t", "x", "y", "z"):
        if need not in idx:
            raise ValueError(f"PEPT data: no '{need}' column (columns: {', '.join(names)})")
    labels = data[:, idx["label"]] if "label" in idx else np.zeros(len(data))
    out = {}
    for lab in np.unique(labels):
        rows = data[labels == lab]
        rows = rows[np.argsort(rows[:, idx["t"]], kind="stable")]
        err = rows[:, idx["error"]] * 1e-3 if "error" in idx else np.zeros(len(rows))
        key = int(lab) if float(lab).is_integer() else float(lab)
        out[key] = {"t": rows[:, idx["t"]] * 1e-3,
                    "position": rows[:, [idx["x"], idx["y"], idx["z"]]] * 1e-3,
                    "error": err}
    return out
