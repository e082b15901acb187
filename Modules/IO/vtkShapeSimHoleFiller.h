// Private to ShapeSim::IO: fills a hole of a triangle surface with a patch that
// continues the surface's curvature (Liepa 2003, "Filling holes in meshes"),
// by CGAL's Polygon Mesh Processing: a minimal-area / least-dihedral
// triangulation of the boundary loop, refined to the edge density of the rim,
// then faired by solving a (bi)harmonic system (Eigen's SparseLU) with the
// surrounding rings held fixed.
//
// The validator uses it on the winding-number path for holes above its small-
// hole limit. The surface is copied once (SetSurface); each successful fill is
// appended to that copy, so later fills see (and are checked against) earlier
// ones. A fill is refused (FillHole returns false, GetFailure() says why) when
// the triangulation does not fit a manifold neighbourhood, the triangulation
// or fairing fails, the patch is larger than allowed, or it cuts its piece of
// the surface (a patch triangle intersects a triangle of that piece, or of
// the patch, that it shares no vertex with).
#ifndef vtkShapeSimHoleFiller_h
#define vtkShapeSimHoleFiller_h

#include "vtkObject.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

class vtkShapeSimHoleFiller : public vtkObject
{
public:
  static vtkShapeSimHoleFiller* New();
  vtkTypeMacro(vtkShapeSimHoleFiller, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Continuity of the faired patch with the surrounding surface: 0 (harmonic:
  // a membrane, flattest), 1 (biharmonic: tangent planes continue; default),
  // 2 (triharmonic: curvature continues).
  vtkSetClampMacro(FairingContinuity, int, 0, 2);
  vtkGetMacro(FairingContinuity, int);

  // Vertex rings around the hole taken into the local mesh the patch is built
  // and faired on. Default 4: fairing of continuity k reads k+1 rings.
  vtkSetClampMacro(Rings, int, 2, 16);
  vtkGetMacro(Rings, int);

  // The surface: `points` 3 coordinates each, `triangles` 3 point ids each,
  // oriented consistently across manifold edges; `labels` (optional) one per
  // triangle, its piece: a patch is checked against its own piece only
  // (separate pieces may overlap in the data, and volumes of closed pieces
  // add up anyway).
  void SetSurface(vtkIdType numberOfPoints,
    const double* points,
    vtkIdType numberOfTriangles,
    const vtkIdType* triangles,
    const vtkIdType* labels = nullptr);

  // Fills the hole bounded by `loop`: its vertices in the order the faces run
  // the boundary edges (loop[i] -> loop[i+1] is an edge of a face). On
  // success appends the patch to the surface and returns true; its new points
  // (3 coordinates each) are numbered from the surface's point count before
  // the call, `newTriangles` holds 3 ids per new face, `area` its area. A
  // patch larger than `maxArea` is refused.
  bool FillHole(const std::vector<vtkIdType>& loop,
    double maxArea,
    std::vector<double>& newPoints,
    std::vector<vtkIdType>& newTriangles,
    double& area);

  // Appends faces made elsewhere (a fan), so later patches are checked
  // against them: new points numbered as by FillHole, `label` their piece.
  void AddPatch(const std::vector<double>& newPoints,
    const std::vector<vtkIdType>& newTriangles,
    vtkIdType label);

  // Why the last FillHole returned false (the failure at FairingContinuity).
  const std::string& GetFailure() const { return this->Failure; }

  // The fairing of the last accepted patch: FairingContinuity, a lower one
  // where that patch would have cut the surface, or -1 (refined, not faired).
  int GetLastContinuity() const { return this->LastContinuity; }

protected:
  vtkShapeSimHoleFiller();
  ~vtkShapeSimHoleFiller() override;

private:
  bool FillHoleUnguarded(const std::vector<vtkIdType>& loop,
    double maxArea,
    std::vector<double>& newPoints,
    std::vector<vtkIdType>& newTriangles,
    double& area);
  vtkShapeSimHoleFiller(const vtkShapeSimHoleFiller&) = delete;
  void operator=(const vtkShapeSimHoleFiller&) = delete;

  struct Surface;
  bool Fail(const std::string& why);

  int FairingContinuity = 1;
  int Rings = 4;
  int LastContinuity = -2;
  std::unique_ptr<Surface> Mesh;
  std::string Failure;
};

#endif
