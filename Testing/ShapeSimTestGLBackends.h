// The off-screen GL backends this build has, for tests that run once per
// backend: OSMesa is optional (SHAPESIM_ENABLE_OSMESA, defined for every test
// as SHAPESIM_HAVE_OSMESA by Testing/CMakeLists.txt), EGL always built.
#ifndef ShapeSimTestGLBackends_h
#define ShapeSimTestGLBackends_h

#include <string>
#include <vector>

namespace shapesim_testing
{
inline bool OSMesaBuilt()
{
  return SHAPESIM_HAVE_OSMESA != 0;
}

// {"osmesa", "egl"}, or {"egl"} in a build without OSMesa.
inline std::vector<std::string> BuiltGLBackends()
{
  if (OSMesaBuilt())
  {
    return { "osmesa", "egl" };
  }
  return { "egl" };
}
}

#endif
