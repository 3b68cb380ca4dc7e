#!/usr/bin/python3
"""VTK's CPU ray cast mapper on the same volume, transfer function, camera
and picture size as `raycast volume --frames N --json` (issue 21).

  xvfb-run -a -s "-screen 0 1024x768x24" /usr/bin/python3 bench/volume/vtk_compare.py \
      VOLUME.nii RAYCAST.json FRAMES [TF_OFFSET]

VOLUME.nii: a NIfTI-1 uint16 file as `raycast volume --save-volume` writes it
(352-byte header, sform diagonal); RAYCAST.json: raycast's benchmark output
(camera, step, size); TF_OFFSET: added to the transfer function's values
(1024 for voxels stored as HU + 1024). Prints one JSON line: fps, ms per frame.
"""
import json
import struct
import sys
import time

# The OpenGL2 volume module first: it registers the factory overrides.
import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
from vtkmodules.vtkIOImage import vtkImageImport
from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkRenderer, vtkRenderWindow, vtkVolume,
                                         vtkVolumeProperty)
from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper

# raycast's ct-bone preset (src/volume/volume.cpp): value, r, g, b, opacity per mm.
CT_BONE = [(-1000, 0, 0, 0, 0), (150, 0.55, 0.25, 0.15, 0), (300, 0.9, 0.7, 0.55, 0.15),
           (700, 1, 0.95, 0.85, 0.6), (3000, 1, 1, 1, 0.9)]


def main():
    path, js, frames = sys.argv[1], sys.argv[2], int(sys.argv[3])
    offset = float(sys.argv[4]) if len(sys.argv) > 4 else 0.0
    info = json.load(open(js))
    data = open(path, "rb").read()
    dims = struct.unpack_from("<8h", data, 40)
    nx, ny, nz = dims[1], dims[2], dims[3]
    srow = [struct.unpack_from("<4f", data, 280 + 16 * r) for r in range(3)]
    spacing = (srow[0][0], srow[1][1], srow[2][2])
    origin = (srow[0][3], srow[1][3], srow[2][3])
    voxels = data[352:352 + 2 * nx * ny * nz]

    imp = vtkImageImport()
    imp.CopyImportVoidPointer(voxels, len(voxels))
    imp.SetDataScalarTypeToUnsignedShort()
    imp.SetNumberOfScalarComponents(1)
    imp.SetWholeExtent(0, nx - 1, 0, ny - 1, 0, nz - 1)
    imp.SetDataExtentToWholeExtent()
    imp.SetDataSpacing(*spacing)
    imp.SetDataOrigin(*origin)
    imp.Update()

    color = vtkColorTransferFunction()
    opacity = vtkPiecewiseFunction()
    for v, r, g, b, a in CT_BONE:
        color.AddRGBPoint(v + offset, r, g, b)
        opacity.AddPoint(v + offset, a)
    prop = vtkVolumeProperty()
    prop.SetColor(color)
    prop.SetScalarOpacity(opacity)
    prop.SetScalarOpacityUnitDistance(1.0)  # opacity per mm, as raycast's
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()

    mapper = vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputConnection(imp.GetOutputPort())
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetSampleDistance(info["step_mm"])
    mapper.SetImageSampleDistance(1.0)
    mapper.SetNumberOfThreads(int(info["threads"]) or 2)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)

    ren = vtkRenderer()
    ren.AddVolume(volume)
    ren.SetBackground(0, 0, 0)
    win = vtkRenderWindow()
    win.SetSize(int(info["width"]), int(info["height"]))
    win.AddRenderer(ren)
    cam = ren.GetActiveCamera()
    c = info["camera"]
    cam.SetPosition(*c["eye"])
    cam.SetFocalPoint(*c["center"])
    cam.SetViewUp(*c["up"])
    cam.SetViewAngle(c["fov"])
    ren.ResetCameraClippingRange()
    win.Render()  # the first frame builds VTK's tables: not timed
    orbit = c.get("orbit_degrees_per_frame", 0)
    total = 0.0
    for _ in range(frames):
        if orbit:
            cam.Azimuth(orbit)
            ren.ResetCameraClippingRange()
        else:
            cam.Modified()
        t = time.perf_counter()
        win.Render()
        total += time.perf_counter() - t
    print(json.dumps({"frames": frames, "seconds": total, "fps": frames / total,
                      "ms_per_frame": 1000 * total / frames}))
    if len(sys.argv) > 5:
        from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter
        from vtkmodules.vtkIOImage import vtkPNGWriter
        grab = vtkWindowToImageFilter()
        grab.SetInput(win)
        grab.Update()
        w = vtkPNGWriter()
        w.SetFileName(sys.argv[5])
        w.SetInputConnection(grab.GetOutputPort())
        w.Write()


if __name__ == "__main__":
    main()
