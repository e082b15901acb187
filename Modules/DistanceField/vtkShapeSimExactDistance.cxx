#include "vtkShapeSimExactDistance.h"

#include "vtkShapeSimGridLineCrossings.h"
#include "vtkShapeSimTriangleBVH.h"
#include "vtkShapeSimWindingNumber.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCommand.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <vector>

vtkStandardNewMacro(vtkShapeSimExactDistance);

namespace
{
using Vec3 = vtkShapeSimTriangleBVH::Vec3;
using Triangle = std::array<int64_t, 3>;

struct Mesh
{
  std::vector<Vec3> Points;
  std::vector<Triangle> Triangles;
};

void ExtractTriangles(vtkPolyData* surface, Mesh& mesh)
{
  mesh.Points.clear();
  mesh.Triangles.clear();
  vtkPoints* points = surface ? surface->GetPoints() : nullptr;
  if (!points || !surface->GetPolys())
  {
    return;
  }
  mesh.Points.resize(points->GetNumberOfPoints());
  for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i)
  {
    points->GetPoint(i, mesh.Points[i].data());
  }
  mesh.Triangles.reserve(surface->GetPolys()->GetNumberOfCells());
  auto cells = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    cells->GetCurrentCell(n, ids);
    // The filter triangulates its input; a fan keeps other callers working
    // for convex polygons.
    for (vtkIdType k = 1; k + 1 < n; ++k)
    {
      mesh.Triangles.push_back({ ids[0], ids[k], ids[k + 1] });
    }
  }
}

// Adds to votes[] the inside/outside votes of the two half-rays along `axis`
// through every grid point, by the parity of their crossings (parity, not
// winding, so patches of triangles wound the wrong way do not matter): +-2
// from a line with an even number of crossings, +-1 from each half-ray of a
// line with an odd number (it passed through a hole).
long long VoteAlongAxis(const Mesh& mesh,
  int axis,
  const int dims[3],
  const double origin[3],
  double h,
  int8_t* votes)
{
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;
  const int nu = dims[u], nv = dims[v], na = dims[axis];
  const vtkIdType stride[3] = { 1, dims[0], static_cast<vtkIdType>(dims[0]) * dims[1] };
  auto corner = [&mesh](int64_t t, int k) { return mesh.Points[mesh.Triangles[t][k]].data(); };
  vtkShapeSimGridLineCrossings lines;
  lines.Build(static_cast<int64_t>(mesh.Triangles.size()), corner, axis, dims, origin, h);

  std::atomic<long long> inconsistent(0);
  vtkSMPTools::For(0,
    nv,
    [&](int vBegin, int vEnd)
    {
      std::vector<vtkShapeSimGridLineCrossings::Crossing> crossings;
      long long localInconsistent = 0;
      for (int iv = vBegin; iv < vEnd; ++iv)
      {
        lines.Collect(iv, corner, crossings);
        size_t c = 0;
        for (int iu = 0; iu < nu; ++iu)
        {
          const size_t first = c;
          while (c < crossings.size() && crossings[c].Line == iu)
          {
            ++c;
          }
          const size_t last = c;
          const int total = static_cast<int>(last - first);
          if (total % 2 != 0)
          {
            ++localInconsistent;
          }
          vtkIdType index = static_cast<vtkIdType>(iu) * stride[u] + iv * stride[v];
          size_t next = first;
          int fromBelow = 0;
          for (int ia = 0; ia < na; ++ia, index += stride[axis])
          {
            const double x = origin[axis] + ia * h;
            while (next < last && crossings[next].Position < x)
            {
              ++fromBelow;
              ++next;
            }
            const int fromAbove = total - fromBelow;
            const int below = fromBelow % 2 != 0 ? 1 : -1;
            const int above = fromAbove % 2 != 0 ? 1 : -1;
            votes[index] += static_cast<int8_t>(total % 2 == 0 ? 2 * below : below + above);
          }
        }
      }
      inconsistent += localInconsistent;
    });
  return inconsistent.load();
}
}

vtkShapeSimExactDistance::vtkShapeSimExactDistance() = default;
vtkShapeSimExactDistance::~vtkShapeSimExactDistance() = default;

void vtkShapeSimExactDistance::PieceLayers(int layers,
  int piece,
  int numberOfPieces,
  int& first,
  int& end)
{
  const long long n = std::max(1, numberOfPieces);
  const long long p = std::clamp<long long>(piece, 0, n - 1);
  first = static_cast<int>(layers * p / n);
  end = static_cast<int>(layers * (p + 1) / n);
}

void vtkShapeSimExactDistance::SetSurface(vtkPolyData* surface)
{
  this->Surface = surface;
  this->Modified();
}

bool vtkShapeSimExactDistance::Compute(const int dims[3],
  const double origin[3],
  double h,
  float* values)
{
  this->NumberOfInconsistentLines = 0;
  this->NumberOfNormalSigns = 0;
  Mesh mesh;
  ExtractTriangles(this->Surface, mesh);
  if (mesh.Triangles.empty())
  {
    return false;
  }
  auto progress = [this](double fraction)
  { this->InvokeEvent(vtkCommand::ProgressEvent, &fraction); };

  const vtkIdType total = static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2];
  // With SignByWindingNumber the votes are +1 inside / -1 outside by w > 1/2.
  std::vector<int8_t> votes(total, 0);
  auto vote = [&]()
  {
    if (this->SignByWindingNumber)
    {
      static_assert(sizeof(Vec3) == 3 * sizeof(double), "points must be packed");
      vtkNew<vtkShapeSimWindingNumber> winding;
      winding->SetTriangles(static_cast<int64_t>(mesh.Points.size()),
        mesh.Points.front().data(),
        static_cast<int64_t>(mesh.Triangles.size()),
        mesh.Triangles.front().data());
      std::vector<unsigned char> inside(total);
      winding->ComputeOccupancy(dims, origin, h, inside.data());
      for (vtkIdType i = 0; i < total; ++i)
      {
        votes[i] = inside[i] ? 1 : -1;
      }
      return;
    }
    // The longest axis first: its lines are the fewest.
    int axes[3] = { 0, 1, 2 };
    std::stable_sort(axes, axes + 3, [&](int a, int b) { return dims[a] > dims[b]; });
    for (int k = 0; k < 3; ++k)
    {
      this->NumberOfInconsistentLines +=
        VoteAlongAxis(mesh, axes[k], dims, origin, h, votes.data());
      if (k == 0 && this->SurfaceClosed && this->NumberOfInconsistentLines == 0)
      {
        break; // every other line would vote the same
      }
    }
  };
  // The tree does not depend on the votes: build it while they run (their
  // own loop is nested and takes whichever threads are free).
  vtkShapeSimTriangleBVH bvh;
  vtkSMPTools::For(0,
    2,
    1,
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType job = begin; job < end; ++job)
      {
        if (job == 0)
        {
          bvh.Build(mesh.Points, mesh.Triangles);
        }
        else
        {
          vote();
        }
      }
    });
  progress(0.1);
  auto normal = [&mesh](int64_t t)
  {
    const Vec3& a = mesh.Points[mesh.Triangles[t][0]];
    const Vec3& b = mesh.Points[mesh.Triangles[t][1]];
    const Vec3& c = mesh.Points[mesh.Triangles[t][2]];
    const double ab[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
    const double ac[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
    return Vec3{
      ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]
    };
  };

  // Rows along x, in blocks so progress is reported from this thread. Each
  // block ends with the threads waiting for each other, which on a loaded
  // machine costs time slices: blocks of at least 2^18 points, at most 50.
  // With pieces, only this piece's z layers (the votes above cover the whole
  // grid, so every point gets exactly the value a whole computation gives).
  int firstLayer, endLayer;
  PieceLayers(dims[2], this->Piece, this->NumberOfPieces, firstLayer, endLayer);
  const vtkIdType firstRow = static_cast<vtkIdType>(dims[1]) * firstLayer;
  const vtkIdType rows = static_cast<vtkIdType>(dims[1]) * (endLayer - firstLayer);
  const vtkIdType points = rows * dims[0];
  const vtkIdType blocks = std::max<vtkIdType>(1, std::min<vtkIdType>({ rows, 50, points >> 18 }));
  std::atomic<long long> normalSigns(0);
  const double cutOff2 = this->MaximumDistance * this->MaximumDistance;
  for (vtkIdType b = 0; b < blocks; ++b)
  {
    const vtkIdType rowBegin = firstRow + rows * b / blocks;
    const vtkIdType rowEnd = firstRow + rows * (b + 1) / blocks;
    vtkSMPTools::For(rowBegin,
      rowEnd,
      [&](vtkIdType begin, vtkIdType end)
      {
        long long localNormalSigns = 0;
        int64_t rowHint = -1;
        for (vtkIdType row = begin; row < end; ++row)
        {
          const int j = static_cast<int>(row % dims[1]);
          const int k = static_cast<int>(row / dims[1]);
          Vec3 p = { origin[0], origin[1] + j * h, origin[2] + k * h };
          int64_t hint = rowHint;
          vtkIdType index = row * dims[0];
          for (int i = 0; i < dims[0]; ++i, ++index)
          {
            p[0] = origin[0] + i * h;
            int64_t nearest;
            const double d = std::min(
              std::sqrt(bvh.ClosestTriangle(p, hint, cutOff2, nearest)), this->MaximumDistance);
            if (nearest >= 0)
            {
              hint = nearest;
            }
            if (i == 0)
            {
              rowHint = hint;
            }
            bool inside = votes[index] > 0;
            if (votes[index] == 0)
            {
              if (nearest < 0)
              {
                // Beyond the cut-off; the normal needs the nearest triangle.
                bvh.ClosestTriangle(p, hint, nearest);
              }
              Vec3 closest;
              bvh.TriangleDistance2(p, nearest, &closest);
              const Vec3 n = normal(nearest);
              inside = (p[0] - closest[0]) * n[0] + (p[1] - closest[1]) * n[1] +
                         (p[2] - closest[2]) * n[2] <
                       0.0;
              ++localNormalSigns;
            }
            values[index] = static_cast<float>(inside ? -d : d);
          }
        }
        normalSigns += localNormalSigns;
      });
    progress(0.1 + 0.9 * (b + 1) / blocks);
  }
  this->NumberOfNormalSigns = normalSigns.load();
  return true;
}

void vtkShapeSimExactDistance::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Surface: " << this->Surface.Get() << "\n";
  os << indent << "SurfaceClosed: " << this->SurfaceClosed << "\n";
  os << indent << "SignByWindingNumber: " << this->SignByWindingNumber << "\n";
  os << indent << "MaximumDistance: " << this->MaximumDistance << "\n";
  os << indent << "Piece: " << this->Piece << " of " << this->NumberOfPieces << "\n";
  os << indent << "NumberOfInconsistentLines: " << this->NumberOfInconsistentLines << "\n";
  os << indent << "NumberOfNormalSigns: " << this->NumberOfNormalSigns << "\n";
}
