"""Run by pvpython (ParaView's Python, no display needed) for test_readers.py: opens an XDMF
file as a ParaView user would and prints, as one JSON object, what ParaView sees at the
first and the last time step: the reader, the times, and per step the point and cell
counts and, per point or cell array, its components and each component's range.

Usage: pvpython --force-offscreen-rendering pv_read.py FILE.xmf default|legacy
  default: OpenDataFile, i.e. the reader ParaView picks when a user opens the file (for
           .xmf in ParaView 5.11 one of the Xdmf3 readers);
  legacy:  the older XDMF (version 2) reader, XDMFReader."""
import json
import sys

from paraview import servermanager as sm
from paraview.simple import OpenDataFile, XDMFReader

path, which = sys.argv[1], sys.argv[2]
reader = OpenDataFile(path) if which == "default" else XDMFReader(FileNames=[path])
if reader is None:
    sys.exit(f"ParaView has no reader for {path}")
reader.UpdatePipelineInformation()
times = [float(t) for t in (reader.TimestepValues or [])]


def arrays(data):
    out = {}
    for i in range(data.GetNumberOfArrays()):
        a = data.GetArray(i)
        out[a.GetName()] = [list(a.GetRange(c)) for c in range(a.GetNumberOfComponents())]
    return out


steps = []
for t in (times[0], times[-1]) if times else ():
    reader.UpdatePipeline(t)
    d = sm.Fetch(reader)
    # The legacy reader may wrap the grid in a multiblock of one block.
    while d.IsA("vtkMultiBlockDataSet") and d.GetNumberOfBlocks() == 1:
        d = d.GetBlock(0)
    steps.append({"time": t, "class": d.GetClassName(), "points": d.GetNumberOfPoints(),
                  "cells": d.GetNumberOfCells(), "point_arrays": arrays(d.GetPointData()),
                  "cell_arrays": arrays(d.GetCellData())})
print("PV_READ " + json.dumps({"reader": reader.GetXMLName(), "times": times, "steps": steps}))
