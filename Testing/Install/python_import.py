"""The installed shapesim package works from the install prefix alone: it is found there,
its extension modules find the installed libraries (RPATH), and a filter runs."""

import math
import os
import sys

prefix = os.path.realpath(sys.argv[1])
import shapesim  # noqa: E402

where = os.path.realpath(shapesim.__file__)
assert where.startswith(prefix + os.sep), f"shapesim from {where}, not from {prefix}"
for module in shapesim.MODULES:
    path = os.path.realpath(getattr(shapesim, module).__file__)
    assert path.startswith(prefix + os.sep), f"{module} from {path}"

sphere = shapesim.vtkShapeSimShapeSource()
sphere.SetShapeByName("sphere")
sphere.SetRadius(1.0)
mass = shapesim.vtkShapeSimMassProperties()
mass.SetInputConnection(sphere.GetOutputPort())
mass.Update()
volume = mass.GetVolume()
assert 0.99 * 4 / 3 * math.pi < volume < 4 / 3 * math.pi, volume
print(f"1 passed, 0 failed: shapesim from {where}, sphere volume {volume:.6f}")
