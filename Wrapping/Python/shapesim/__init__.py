"""ShapeSim: geometric 3D shape comparison (Novotni & Klein) as VTK filters.

Every class of every ShapeSim VTK module is available both from its own
extension module and from this package directly::

    import shapesim
    reader = shapesim.vtkShapeSimMeshReader()           # flat namespace
    from shapesim.ShapeSimIO import vtkShapeSimMeshReader  # per module

The modules are imported here in dependency order with ShapeSimRendering
first: its library must be loaded before VTK's OpenGL libraries for the
z-buffer distance field and the pictures to work off-screen (see
Documentation/python.md). A script that imported vtkmodules.vtkRenderingOpenGL2
(or ``vtk``) before shapesim still works, except that those GL paths then
report a VTK error instead of rendering.

ShapeSimDistanceFieldOpenGL holds the z-buffer distance field's rendering step
(an object-factory override of ShapeSimDistanceField's
vtkShapeSimSliceDepthRenderer); importing it registers the override, so the
ZBuffer backend of vtkShapeSimSignedDistanceField works as soon as shapesim is
imported.
"""

from . import ShapeSimRendering
from . import ShapeSimCore
from . import ShapeSimSources
from . import ShapeSimDistanceField
from . import ShapeSimDistanceFieldOpenGL
from . import ShapeSimIO
from . import ShapeSimGeometry
from . import ShapeSimSimilarity
from . import ShapeSimCollections
from . import ShapeSimVisualization

from .ShapeSimRendering import *  # noqa: F401,F403
from .ShapeSimCore import *  # noqa: F401,F403
from .ShapeSimSources import *  # noqa: F401,F403
from .ShapeSimDistanceField import *  # noqa: F401,F403
from .ShapeSimDistanceFieldOpenGL import *  # noqa: F401,F403
from .ShapeSimIO import *  # noqa: F401,F403
from .ShapeSimGeometry import *  # noqa: F401,F403
from .ShapeSimSimilarity import *  # noqa: F401,F403
from .ShapeSimCollections import *  # noqa: F401,F403
from .ShapeSimVisualization import *  # noqa: F401,F403

MODULES = (
    "ShapeSimCore",
    "ShapeSimRendering",
    "ShapeSimSources",
    "ShapeSimDistanceField",
    "ShapeSimDistanceFieldOpenGL",
    "ShapeSimIO",
    "ShapeSimGeometry",
    "ShapeSimSimilarity",
    "ShapeSimCollections",
    "ShapeSimVisualization",
)
