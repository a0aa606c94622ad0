"""Reading a Wurster run directory (particles.h5, gas.h5, the CSV tables, the config).

The files are those `wurster run` writes (README "Run directory"): particles.h5 holds the
frames stacked, /frames/{time,step,offset,count} and /particles/<name> with `count` rows
per frame from `offset`; gas.h5 holds /fields/<name> as [frame, nz, ny, nx(, 3)] with the
grid in the file's attributes (cells nx ny nz, lower, spacing) and, when the gas solver has
solid cells, /blocked [nz, ny, nx]. Files of a run still being written are opened in SWMR
mode."""
import csv
import os

import h5py
import numpy as np

__all__ = ["Run", "load_run", "RunError"]


class RunError(ValueError):
    """A run directory that cannot be read: names the file and what is wrong."""


def _open_h5(path):
    try:
        return h5py.File(path, "r", swmr=True)
    except OSError:
        try:
            return h5py.File(path, "r")
        except OSError as e:
            raise RunError(f"{path}: cannot open as HDF5 ({e}); if the run was killed, "
                           "`wurster repair RUN_DIR` clears its write marks") from None


def _read_csv(path):
    """A CSV table as a dict of numpy arrays (numbers where a whole column parses)."""
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    head, body = rows[0], rows[1:]
    out = {}
    for j, name in enumerate(head):
        col = [r[j] if j < len(r) else "" for r in body]
        try:
            out[name] = np.array([float(v) for v in col])
        except ValueError:
            out[name] = np.array(col, dtype=object)
    return out


class Run:
    """One run directory. Arrays are read when asked for; `frames` is small and read at once.

    Attributes: path, config (dict, from config.resolved.yaml), frames (dict: time, step,
    offset, count), n_frames, particle_fields (names in particles.h5), gas_fields (names in
    gas.h5), grid (dict: cells, lower, spacing, blocked or None), balances, timings,
    coating, exchange (dicts of arrays from the CSV files, or None when absent)."""

    def __init__(self, path):
        self.path = os.path.abspath(path)
        if not os.path.isdir(self.path):
            raise RunError(f"{path}: not a directory")
        self._particles = os.path.join(self.path, "particles.h5")
        if not os.path.exists(self._particles):
            raise RunError(f"{path}: no particles.h5 (not a Wurster run directory?)")
        with _open_h5(self._particles) as f:
            if "frames" not in f or "particles" not in f:
                raise RunError(f"{self._particles}: no /frames or /particles group")
            self.frames = {k: f["frames"][k][:] for k in ("time", "step", "offset", "count")}
            self.particle_fields = sorted(f["particles"].keys())
            self.units = {k: f["particles"][k].attrs.get("unit", b"").decode()
                          if isinstance(f["particles"][k].attrs.get("unit", b""), bytes)
                          else str(f["particles"][k].attrs.get("unit", ""))
                          for k in self.particle_fields}
        self.n_frames = len(self.frames["time"])
        self._gas = os.path.join(self.path, "gas.h5")
        self.gas_fields, self.grid = [], None
        if os.path.exists(self._gas):
            with _open_h5(self._gas) as g:
                self.gas_fields = sorted(g["fields"].keys()) if "fields" in g else []
                cells = [int(c) for c in g.attrs["cells"]]
                self.grid = {"cells": cells, "lower": np.array(g.attrs["lower"], dtype=float),
                             "spacing": np.array(g.attrs["spacing"], dtype=float),
                             "blocked": g["blocked"][:].astype(bool) if "blocked" in g else None}
                self.gas_times = g["frames/time"][:] if "frames" in g else self.frames["time"]
        self.config = {}
        cfg = os.path.join(self.path, "config.resolved.yaml")
        if os.path.exists(cfg):
            import yaml
            with open(cfg) as f:
                self.config = yaml.safe_load(f) or {}
        self.balances = _read_csv(os.path.join(self.path, "balances.csv"))
        self.timings = _read_csv(os.path.join(self.path, "timings.csv"))
        self.coating = _read_csv(os.path.join(self.path, "coating.csv"))
        self.exchange = _read_csv(os.path.join(self.path, "exchange.csv"))

    def __repr__(self):
        t = self.frames["time"]
        span = f"{t[0]:g}-{t[-1]:g} s" if len(t) else "no frames"
        n = int(self.frames["count"][-1]) if len(t) else 0
        gas = (f", gas {self.grid['cells'][0]}x{self.grid['cells'][1]}x{self.grid['cells'][2]}"
               f" cells ({', '.join(self.gas_fields)})" if self.grid else ", no gas.h5")
        name = self.config.get("run", {}).get("name", os.path.basename(self.path))
        return (f"<wurster.Run '{name}': {self.n_frames} frames, {span}, {n} particles "
                f"({', '.join(self.particle_fields)}){gas}>")

    def _frame_index(self, frame):
        k = int(frame)
        if k < 0:
            k += self.n_frames
        if not 0 <= k < self.n_frames:
            raise IndexError(f"frame {frame}: the run has {self.n_frames} frames")
        return k

    def particles(self, frame=-1, fields=None, as_frame=False):
        """The particles of one frame: dict name -> numpy array (vectors as [n, 3]), or a
        pandas DataFrame with as_frame=True (vectors as name_x, name_y, name_z columns).
        Rows sorted by particle id."""
        k = self._frame_index(frame)
        o, c = int(self.frames["offset"][k]), int(self.frames["count"][k])
        names = self.particle_fields if fields is None else list(fields)
        with _open_h5(self._particles) as f:
            for n in names:
                if n not in f["particles"]:
                    raise KeyError(f"particles.h5 has no field '{n}' (has: {', '.join(self.particle_fields)})")
            out = {n: f["particles"][n][o:o + c] for n in names}
            ids = out["id"] if "id" in out else f["particles/id"][o:o + c]
        order = np.argsort(ids, kind="stable")
        out = {n: v[order] for n, v in out.items()}
        if not as_frame:
            return out
        import pandas as pd
        cols = {}
        for n, v in out.items():
            if v.ndim == 2:
                for j, a in enumerate("xyz"[:v.shape[1]]):
                    cols[f"{n}_{a}"] = v[:, j]
            else:
                cols[n] = v
        return pd.DataFrame(cols)

    def trajectories(self, field="position", ids=None):
        """Every frame's values of one field per particle: (times [F], ids [N], values
        [F, N(, 3)]) with NaN where a particle is absent from a frame."""
        with _open_h5(self._particles) as f:
            all_ids = f["particles/id"][:]
            vals = f["particles"][field][:]
        want = np.unique(all_ids) if ids is None else np.asarray(sorted(ids), dtype=all_ids.dtype)
        shape = (self.n_frames, len(want)) + vals.shape[1:]
        out = np.full(shape, np.nan)
        for k in range(self.n_frames):
            o, c = int(self.frames["offset"][k]), int(self.frames["count"][k])
            fid = all_ids[o:o + c]
            pos = np.searchsorted(want, fid)
            ok = (pos < len(want)) & (want[np.minimum(pos, len(want) - 1)] == fid)
            out[k, pos[ok]] = vals[o:o + c][ok]
        return self.frames["time"].copy(), want, out

    def gas(self, frame=-1, fields=None):
        """The gas fields of one output frame: dict name -> array [nz, ny, nx(, 3)] on the
        coupling grid (cell centres; see `cell_centres`)."""
        if self.grid is None:
            raise RunError(f"{self.path}: no gas.h5 in this run")
        names = self.gas_fields if fields is None else list(fields)
        with _open_h5(self._gas) as g:
            n = g["fields"][self.gas_fields[0]].shape[0]
            k = int(frame) + (n if int(frame) < 0 else 0)
            if not 0 <= k < n:
                raise IndexError(f"gas frame {frame}: gas.h5 has {n} frames")
            return {m: g["fields"][m][k] for m in names}

    def cell_centres(self):
        """x, y, z of the cell centres, 1-D each (the grid is uniform)."""
        g = self.grid
        return tuple(g["lower"][d] + (np.arange(g["cells"][d]) + 0.5) * g["spacing"][d]
                     for d in range(3))


def load_run(path):
    """Opens a run directory written by `wurster run`: `r = wurster.load_run('runs/quickstart')`."""
    return Run(path)
