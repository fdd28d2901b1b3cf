#!/usr/bin/env pvpython
# Opens ParaView files through ParaView's own readers (pvpython, no display needed) and prints, as
# JSON, what ParaView sees in each: the reader it picked, the numbers of points and cells, every
# point and cell array with its number of components and range (component-wise for vectors: the
# magnitude's range is ParaView's -1), and the time steps of a series. tests/cli/test_paraview.cpp
# compares this with the CSV files the same command wrote.
#   pvpython scripts/paraview_check.py FILE.xdmf [...]
import json
import sys

from paraview.simple import OpenDataFile


def arrays(field):
    out = {}
    for name in field.keys():
        a = field[name]
        n = a.GetNumberOfComponents()
        out[name] = {"components": n, "range": [list(a.GetRange(c)) for c in range(n)]}
    return out


result = {}
for path in sys.argv[1:]:
    reader = OpenDataFile(path)
    if reader is None:
        result[path] = {"error": "ParaView has no reader for it"}
        continue
    times = list(getattr(reader, "TimestepValues", None) or [])
    reader.UpdatePipeline(times[-1] if times else 0.0)
    info = reader.GetDataInformation()
    result[path] = {
        "reader": reader.GetXMLLabel(),
        "points": info.GetNumberOfPoints(),
        "cells": info.GetNumberOfCells(),
        "point_arrays": arrays(reader.PointData),
        "cell_arrays": arrays(reader.CellData),
        "timesteps": times,
    }
json.dump(result, sys.stdout, indent=1)
print()
