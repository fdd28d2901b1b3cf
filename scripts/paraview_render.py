#!/usr/bin/env pvbatch
# Pictures of a run rendered by ParaView itself (`grainhodge report --paraview`; pvbatch, under
# xvfb-run when there is no display), from the files grainhodge writes for ParaView:
#   --particles snapshots/particles.xdmf  ->  OUT/paraview_particles.png: the last snapshot's grains
#       of the rear half (z below mid-depth) seen from the front (+z), as spheres of their radius,
#       coloured by the magnitude of their cumulative rotation in degrees (the paper's Fig. 3 view);
#   --vortices VORTICES_DIR (maps.xdmf, extrema.xdmf)  ->  OUT/paraview_vz.png: the middle section's
#       out-of-plane potential v_z with its vortex centres (right-handed green, left-handed magenta).
#   pvbatch scripts/paraview_render.py --out OUT [--particles FILE] [--vortices DIR]
import argparse
import os
import sys

import numpy
from vtkmodules.util.numpy_support import vtk_to_numpy

from paraview import servermanager
from paraview.simple import (Calculator, Clip, ColorBy, CreateView, GetColorTransferFunction, GetScalarBar,
                             Glyph, OpenDataFile, Render, SaveScreenshot, Show, Threshold)

SIZE = [1000, 1400]


def view_from_front(view, bounds):
    """Parallel projection along -z onto the x-y plane, the specimen filling the picture."""
    cx, cy = 0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3])
    view.CameraPosition = [cx, cy, bounds[5] + 10 * (bounds[3] - bounds[2])]
    view.CameraFocalPoint = [cx, cy, 0.5 * (bounds[4] + bounds[5])]
    view.CameraViewUp = [0, 1, 0]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = 0.55 * max(bounds[3] - bounds[2], (bounds[1] - bounds[0]) * SIZE[1] / SIZE[0])
    view.OrientationAxesVisibility = 1


def new_view():
    view = CreateView("RenderView")
    view.ViewSize = SIZE
    view.Background = [1, 1, 1]
    try:  # ParaView >= 5.10: the background is the palette's unless told otherwise
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    return view


def scalar_bar(view, lut, title):
    bar = GetScalarBar(lut, view)
    bar.Title = title
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    bar.Visibility = 1


def particles(path, out):
    reader = OpenDataFile(path)
    times = list(getattr(reader, "TimestepValues", None) or [])
    t = times[-1] if times else 0.0
    reader.UpdatePipeline(t)
    b = reader.GetDataInformation().GetBounds()
    degrees = Calculator(Input=reader, ResultArrayName="rotation_deg", Function="mag(rotation)*57.29577951308232")
    rear = Clip(Input=degrees, ClipType="Plane", Invert=1)  # keeps z below the plane
    rear.ClipType.Origin = [0, 0, 0.5 * (b[4] + b[5])]
    rear.ClipType.Normal = [0, 0, 1]
    spheres = Glyph(Input=rear, GlyphType="Sphere", ScaleArray=["POINTS", "radius"], ScaleFactor=2.0, GlyphMode="All Points")
    spheres.GlyphType.ThetaResolution = spheres.GlyphType.PhiResolution = 12
    view = new_view()
    view.ViewTime = t
    shown = Show(spheres, view)
    ColorBy(shown, ("POINTS", "rotation_deg"))
    # The colour scale ends at the 99th percentile: a few loose surface grains spin far more than
    # the rest and would leave the band in one colour.
    rear.UpdatePipeline(t)
    values = numpy.sort(vtk_to_numpy(servermanager.Fetch(rear).GetPointData().GetArray("rotation_deg")))
    top = float(values[int(0.99 * (len(values) - 1))]) if len(values) else 1.0
    lut = GetColorTransferFunction("rotation_deg")
    lut.ApplyPreset("Viridis (matplotlib)", True)
    lut.RescaleTransferFunction(0.0, top)
    scalar_bar(view, lut, "rotation [deg]")
    view_from_front(view, b)
    Render(view)
    SaveScreenshot(os.path.join(out, "paraview_particles.png"), view, ImageResolution=SIZE)
    return t


def section_depths(data):
    """The z of each section (one image piece per section) of maps.xdmf."""
    depths = []
    stack = [data]
    while stack:
        d = stack.pop()
        if d.IsA("vtkMultiPieceDataSet"):
            stack.extend(d.GetPiece(i) for i in range(d.GetNumberOfPieces()) if d.GetPiece(i) is not None)
        elif d.IsA("vtkMultiBlockDataSet"):
            stack.extend(d.GetBlock(i) for i in range(d.GetNumberOfBlocks()) if d.GetBlock(i) is not None)
        elif d.IsA("vtkDataSet"):
            depths.append(d.GetBounds()[4])
    return sorted(depths)


def at_depth(source, z, tol):
    """The part of `source` within tol of depth z (a section's image, or its vortex centres)."""
    depth = Calculator(Input=source, ResultArrayName="depth", Function="coordsZ")
    keep = Threshold(Input=depth, Scalars=["POINTS", "depth"])
    try:
        keep.LowerThreshold, keep.UpperThreshold = z - tol, z + tol
    except AttributeError:  # ParaView < 5.10
        keep.ThresholdRange = [z - tol, z + tol]
    return keep


def vortices(folder, out):
    maps = OpenDataFile(os.path.join(folder, "maps.xdmf"))
    maps.UpdatePipeline()
    depths = section_depths(servermanager.Fetch(maps))
    if not depths:
        raise SystemExit("paraview_render.py: no sections in " + folder)
    z = depths[len(depths) // 2]
    b = maps.GetDataInformation().GetBounds()
    tol = 1e-6 * max(b[1] - b[0], b[3] - b[2])
    section = at_depth(maps, z, tol)
    valid = Threshold(Input=section, Scalars=["POINTS", "valid"])
    try:
        valid.LowerThreshold, valid.UpperThreshold = 0.5, 1.5
    except AttributeError:
        valid.ThresholdRange = [0.5, 1.5]
    valid.UpdatePipeline()
    view = new_view()
    shown = Show(valid, view)
    ColorBy(shown, ("POINTS", "vz"))
    lo, hi = valid.PointData["vz"].GetRange()
    lut = GetColorTransferFunction("vz")
    lut.ApplyPreset("Cool to Warm", True)
    m = max(abs(lo), abs(hi)) or 1.0
    lut.RescaleTransferFunction(-m, m)  # diverging about 0: minima blue (right-handed), maxima red
    scalar_bar(view, lut, "v_z [m^2]")
    extrema_file = os.path.join(folder, "extrema.xdmf")
    centres = 0
    if os.path.exists(extrema_file):
        extrema = OpenDataFile(extrema_file)
        here = at_depth(extrema, z, tol)
        for sign, colour in ((1, [0.0, 0.6, 0.0]), (-1, [0.8, 0.0, 0.8])):
            kind = Threshold(Input=here, Scalars=["POINTS", "handedness"])
            try:
                kind.LowerThreshold, kind.UpperThreshold = sign - 0.5, sign + 0.5
            except AttributeError:
                kind.ThresholdRange = [sign - 0.5, sign + 0.5]
            kind.UpdatePipeline()
            centres += kind.GetDataInformation().GetNumberOfPoints()
            dots = Glyph(Input=kind, GlyphType="Sphere", ScaleArray=["POINTS", "No scale array"],
                         ScaleFactor=0.04 * (b[1] - b[0]), GlyphMode="All Points")
            d = Show(dots, view)
            ColorBy(d, None)
            d.AmbientColor = d.DiffuseColor = colour
    view_from_front(view, [b[0], b[1], b[2], b[3], z, z])
    Render(view)
    SaveScreenshot(os.path.join(out, "paraview_vz.png"), view, ImageResolution=SIZE)
    return z, centres


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--out", required=True)
    p.add_argument("--particles")
    p.add_argument("--vortices")
    a = p.parse_args()
    if a.particles:
        t = particles(a.particles, a.out)
        print(f"paraview_render.py: {os.path.join(a.out, 'paraview_particles.png')} (eps1 = {t:g})")
    if a.vortices:
        z, n = vortices(a.vortices, a.out)
        print(f"paraview_render.py: {os.path.join(a.out, 'paraview_vz.png')} (section z = {z:g} m, {n} vortex centres)")


if __name__ == "__main__":
    main()
    sys.stdout.flush()
