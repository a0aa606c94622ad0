"""Wurster runs from Python: load a run directory, convert to and from PEPT, plot.

    import wurster
    r = wurster.load_run("runs/quickstart")
    p = r.particles(-1)                # last frame: dict of numpy arrays (as_frame=True: pandas)
    g = r.gas(-1)                      # gas fields [nz, ny, nx(, 3)]
    wurster.to_pept(r, "tracers.csv")  # t x y z error [ms, mm] + label
"""
from .pept import from_pept, to_pept
from .run import Run, RunError, load_run

__version__ = "0.3.0"
__all__ = ["Run", "RunError", "load_run", "to_pept", "from_pept", "__version__"]
