#include "vtkShapeSimExactDistance.h"

#include "vtkShapeSimGridLineCrossings.h"
#include "vtkShapeSimTriangleBVH.h"
#include "vtkShapeSimWindingNumber.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCommand.h"
#include "vtkDoubleArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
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

// The votes of the two half-rays of one line through a point, `fromBelow` of
// its `total` crossings below it: +-2 from a line with an even number of
// crossings, +-1 from each half-ray of a line with an odd number (it passed
// through a hole); positive inside.
int LineVote(int fromBelow, int total)
{
  const int below = fromBelow % 2 != 0 ? 1 : -1;
  const int above = (total - fromBelow) % 2 != 0 ? 1 : -1;
  return total % 2 == 0 ? 2 * below : below + above;
}

// Inside by the nearest triangle's normal (for points whose votes tie).
bool InsideByNearestNormal(const Mesh& mesh,
  const vtkShapeSimTriangleBVH& bvh,
  const Vec3& p,
  int64_t hint,
  int64_t nearest)
{
  if (nearest < 0)
  {
    // Beyond the cut-off; the normal needs the nearest triangle.
    bvh.ClosestTriangle(p, hint, nearest);
  }
  Vec3 closest;
  bvh.TriangleDistance2(p, nearest, &closest);
  const Vec3& a = mesh.Points[mesh.Triangles[nearest][0]];
  const Vec3& b = mesh.Points[mesh.Triangles[nearest][1]];
  const Vec3& c = mesh.Points[mesh.Triangles[nearest][2]];
  const double ab[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double ac[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double n[3] = {
    ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]
  };
  return (p[0] - closest[0]) * n[0] + (p[1] - closest[1]) * n[1] + (p[2] - closest[2]) * n[2] < 0.0;
}

// The tree does not depend on the votes: build it while they run (their own
// loop is nested and takes whichever threads are free).
template<typename Vote>
void BuildTreeWhileVoting(vtkShapeSimTriangleBVH& bvh, const Mesh& mesh, Vote&& vote)
{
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
}

// Lines along `axis` through arbitrary points (not a grid's): the triangles
// binned on a uniform grid across the axis by their projected boxes, so a
// point's line meets only the triangles of its bin, each tested by the grid
// lines' crossing rule (vtkShapeSimGridLineCrossings::Crosses).
class PointLineCrossings
{
public:
  void Build(const Mesh& mesh, int axis)
  {
    this->Axis = axis;
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    const double inf = std::numeric_limits<double>::infinity();
    this->Lo[0] = this->Lo[1] = inf;
    double hi[2] = { -inf, -inf };
    for (const Vec3& x : mesh.Points)
    {
      this->Lo[0] = std::min(this->Lo[0], x[u]);
      this->Lo[1] = std::min(this->Lo[1], x[v]);
      hi[0] = std::max(hi[0], x[u]);
      hi[1] = std::max(hi[1], x[v]);
    }
    this->Hi[0] = hi[0];
    this->Hi[1] = hi[1];
    // About one triangle a bin.
    const double eu = hi[0] - this->Lo[0], ev = hi[1] - this->Lo[1];
    const double n = std::max<double>(1.0, static_cast<double>(mesh.Triangles.size()));
    this->Size = std::max(
      { std::sqrt(eu * ev / n), std::max(eu, ev) / 4096.0, std::numeric_limits<double>::min() });
    for (int d = 0; d < 2; ++d)
    {
      const double e = d == 0 ? eu : ev;
      this->Bins[d] = std::clamp(static_cast<int>(std::ceil(e / this->Size)), 1, 4096);
    }
    // Counting sort of (bin, triangle) pairs.
    this->First.assign(static_cast<size_t>(this->Bins[0]) * this->Bins[1] + 1, 0);
    auto corner = [&mesh](int64_t t, int k) { return mesh.Points[mesh.Triangles[t][k]].data(); };
    const int64_t triangles = static_cast<int64_t>(mesh.Triangles.size());
    for (int pass = 0; pass < 2; ++pass)
    {
      std::vector<int64_t> next;
      if (pass == 1)
      {
        for (size_t b = 1; b < this->First.size(); ++b)
        {
          this->First[b] += this->First[b - 1];
        }
        this->Triangles.resize(this->First.back());
        next.assign(this->First.begin(), this->First.end() - 1);
      }
      for (int64_t t = 0; t < triangles; ++t)
      {
        double p[3][2], w[3];
        if (vtkShapeSimGridLineCrossings::Project(corner, t, axis, p, w) == 0)
        {
          continue; // parallel to the lines: its neighbours are crossed instead
        }
        const int b0 = this->Bin(std::min({ p[0][0], p[1][0], p[2][0] }), 0);
        const int b1 = this->Bin(std::max({ p[0][0], p[1][0], p[2][0] }), 0);
        const int c0 = this->Bin(std::min({ p[0][1], p[1][1], p[2][1] }), 1);
        const int c1 = this->Bin(std::max({ p[0][1], p[1][1], p[2][1] }), 1);
        for (int c = c0; c <= c1; ++c)
        {
          for (int b = b0; b <= b1; ++b)
          {
            const size_t bin = static_cast<size_t>(c) * this->Bins[0] + b;
            if (pass == 0)
            {
              ++this->First[bin + 1];
            }
            else
            {
              this->Triangles[next[bin]++] = t;
            }
          }
        }
      }
    }
  }

  // The number of crossings of the line through `x` along the axis, and of
  // those below x.
  void Count(const Mesh& mesh, const Vec3& x, int& total, int& below) const
  {
    total = below = 0;
    const int u = (this->Axis + 1) % 3, v = (this->Axis + 2) % 3;
    const double q[2] = { x[u], x[v] };
    if (!(q[0] >= this->Lo[0] && q[0] <= this->Hi[0] && q[1] >= this->Lo[1] && q[1] <= this->Hi[1]))
    {
      return;
    }
    const size_t bin = static_cast<size_t>(this->Bin(q[1], 1)) * this->Bins[0] + this->Bin(q[0], 0);
    auto corner = [&mesh](int64_t t, int k) { return mesh.Points[mesh.Triangles[t][k]].data(); };
    for (int64_t s = this->First[bin]; s < this->First[bin + 1]; ++s)
    {
      double p[3][2], w[3], position;
      vtkShapeSimGridLineCrossings::Project(corner, this->Triangles[s], this->Axis, p, w);
      if (vtkShapeSimGridLineCrossings::Crosses(p, w, q, position))
      {
        ++total;
        below += position < x[this->Axis] ? 1 : 0;
      }
    }
  }

private:
  // Monotone in c, so a point inside a triangle's projected box falls in one
  // of the box's bins.
  int Bin(double c, int d) const
  {
    return std::clamp(
      static_cast<int>(std::floor((c - this->Lo[d]) / this->Size)), 0, this->Bins[d] - 1);
  }

  int Axis = 0;
  double Lo[2] = { 0, 0 }, Hi[2] = { 0, 0 };
  double Size = 1.0;
  int Bins[2] = { 1, 1 };
  std::vector<int64_t> First;
  std::vector<int64_t> Triangles;
};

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
      // Where a step along u is shorter in memory than one along the axis,
      // all lines of the slab walk the axis together, so the votes are
      // written in order along u instead of one far-apart point per step
      // (the same sums, in another order).
      const bool together = stride[u] < stride[axis];
      std::vector<size_t> next(together ? nu : 0), end(together ? nu : 0);
      std::vector<int> totals(together ? nu : 0), fromBelow(together ? nu : 0);
      for (int iv = vBegin; iv < vEnd; ++iv)
      {
        lines.Collect(iv, corner, crossings);
        if (together)
        {
          size_t c = 0;
          for (int iu = 0; iu < nu; ++iu)
          {
            next[iu] = c;
            while (c < crossings.size() && crossings[c].Line == iu)
            {
              ++c;
            }
            end[iu] = c;
            totals[iu] = static_cast<int>(c - next[iu]);
            fromBelow[iu] = 0;
            localInconsistent += totals[iu] % 2 != 0 ? 1 : 0;
          }
          for (int ia = 0; ia < na; ++ia)
          {
            const double x = origin[axis] + ia * h;
            int8_t* row = votes + iv * stride[v] + ia * stride[axis];
            for (int iu = 0; iu < nu; ++iu)
            {
              while (next[iu] < end[iu] && crossings[next[iu]].Position < x)
              {
                ++fromBelow[iu];
                ++next[iu];
              }
              row[iu * stride[u]] += static_cast<int8_t>(LineVote(fromBelow[iu], totals[iu]));
            }
          }
          continue;
        }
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
            votes[index] += static_cast<int8_t>(LineVote(fromBelow, total));
          }
        }
      }
      inconsistent += localInconsistent;
    });
  return inconsistent.load();
}

// Eight (or, `lanes` = 16, sixteen) points one tree search: their distances,
// capped at `maximum`, and each lane's nearest triangle kept as the hint of
// its next search.
void SearchEight(const vtkShapeSimTriangleBVH& bvh,
  const Vec3* p,
  int64_t* hints,
  double cutOff2,
  double maximum,
  double* d,
  int lanes = 8)
{
  double d2[16];
  int64_t nearest[16];
  if (lanes == 16)
  {
    bvh.ClosestTriangles16(p, hints, cutOff2, d2, nearest);
  }
  else
  {
    bvh.ClosestTriangles8(p, hints, cutOff2, d2, nearest);
  }
  for (int l = 0; l < lanes; ++l)
  {
    d[l] = std::min(std::sqrt(d2[l]), maximum);
    if (nearest[l] >= 0)
    {
      hints[l] = nearest[l];
    }
  }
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
  vtkShapeSimTriangleBVH bvh;
  BuildTreeWhileVoting(bvh, mesh, vote);
  progress(0.1);

  // Rows along x, in blocks so progress is reported from this thread. Each
  // block ends with the threads waiting for each other, which on a loaded
  // machine costs time slices: blocks of at least 2^18 points, at most 50.
  // With pieces, only this piece's z layers (the votes above cover the whole
  // grid, so every point gets exactly the value a whole computation gives).
  int firstLayer, endLayer;
  PieceLayers(dims[2], this->Piece, this->NumberOfPieces, firstLayer, endLayer);
  const vtkIdType points = static_cast<vtkIdType>(dims[0]) * dims[1] * (endLayer - firstLayer);
  std::atomic<long long> normalSigns(0);
  const double cutOff2 = this->MaximumDistance * this->MaximumDistance;
  // Bricks need no tie of the votes: where one breaks by the nearest
  // triangle's normal, which of two equally near triangles a search finds
  // first matters, so such surfaces keep the point-by-point order.
  const bool bricks = this->Bricks && vtkShapeSimTriangleBVH::HasPacketQueries() &&
                      std::find(votes.begin(), votes.end(), 0) == votes.end();
  if (bricks)
  {
    // Rows of 2 x 2 x 2 bricks along x; where the CPU has AVX-512 (sixteen
    // points a search) bricks one grid plane thick and 4 x 4 across, in rows
    // along the axis `m` they are thin in, so each lane's hint, the nearest
    // triangle of the same lane in the previous brick, is one grid step away
    // (MC22 femur, one thread: 7 % less time at N = 128 and 11 % at 256 than
    // 4 x 2 x 2 bricks, whose hints are four steps away). `m` is the axis
    // whose length is farthest from a multiple of 4 (x on a tie): the last
    // brick of a side that is not a multiple of the brick's repeats its last
    // grid plane (computed again, the same value), and along `m` nothing is
    // repeated. With pieces, z covers this piece's layers only.
    const bool wide = vtkShapeSimTriangleBVH::HasWidePacketQueries();
    const int lo[3] = { 0, 0, firstLayer }, hi[3] = { dims[0], dims[1], endLayer };
    int m = 0;
    if (wide)
    {
      double most = -1.0;
      for (int a = 0; a < 3; ++a)
      {
        const int n = hi[a] - lo[a];
        const double waste = static_cast<double>((n + 3) / 4 * 4 - n) / std::max(1, n);
        if (waste > most)
        {
          most = waste;
          m = a;
        }
      }
    }
    const int u = m == 0 ? 1 : 0, v = m == 2 ? 1 : 2;
    int width[3] = { 2, 2, 2 };
    if (wide)
    {
      width[m] = 1;
      width[u] = width[v] = 4;
    }
    const int lanes = width[0] * width[1] * width[2];
    const int bricksM = (hi[m] - lo[m] + width[m] - 1) / width[m];
    const int bricksU = (hi[u] - lo[u] + width[u] - 1) / width[u];
    const vtkIdType rows =
      static_cast<vtkIdType>(bricksU) * ((hi[v] - lo[v] + width[v] - 1) / width[v]);
    const vtkIdType blocks =
      std::max<vtkIdType>(1, std::min<vtkIdType>({ rows, 50, points >> 18 }));
    for (vtkIdType b = 0; b < blocks; ++b)
    {
      vtkSMPTools::For(rows * b / blocks,
        rows * (b + 1) / blocks,
        [&](vtkIdType begin, vtkIdType end)
        {
          int64_t rowHints[16];
          std::fill(rowHints, rowHints + 16, -1);
          for (vtkIdType row = begin; row < end; ++row)
          {
            int corner[3];
            corner[u] = lo[u] + width[u] * static_cast<int>(row % bricksU);
            corner[v] = lo[v] + width[v] * static_cast<int>(row / bricksU);
            int64_t hints[16];
            std::copy(rowHints, rowHints + lanes, hints);
            for (int brick = 0; brick < bricksM; ++brick)
            {
              corner[m] = lo[m] + width[m] * brick;
              // Lane l: the (l % width[m])-th plane of the brick along m,
              // then along u, then along v.
              Vec3 p[16];
              vtkIdType index[16];
              for (int l = 0; l < lanes; ++l)
              {
                const int offset[3] = {
                  l % width[m], (l / width[m]) % width[u], l / (width[m] * width[u])
                };
                int g[3];
                g[m] = std::min(corner[m] + offset[0], hi[m] - 1);
                g[u] = std::min(corner[u] + offset[1], hi[u] - 1);
                g[v] = std::min(corner[v] + offset[2], hi[v] - 1);
                p[l] = { origin[0] + g[0] * h, origin[1] + g[1] * h, origin[2] + g[2] * h };
                index[l] = g[0] + dims[0] * (g[1] + static_cast<vtkIdType>(dims[1]) * g[2]);
              }
              double d[16];
              SearchEight(bvh, p, hints, cutOff2, this->MaximumDistance, d, lanes);
              for (int l = 0; l < lanes; ++l)
              {
                values[index[l]] = static_cast<float>(votes[index[l]] > 0 ? -d[l] : d[l]);
              }
              if (brick == 0)
              {
                std::copy(hints, hints + lanes, rowHints);
              }
            }
          }
        });
      progress(0.1 + 0.9 * (b + 1) / blocks);
    }
    return true;
  }
  const vtkIdType firstRow = static_cast<vtkIdType>(dims[1]) * firstLayer;
  const vtkIdType rows = static_cast<vtkIdType>(dims[1]) * (endLayer - firstLayer);
  const vtkIdType blocks = std::max<vtkIdType>(1, std::min<vtkIdType>({ rows, 50, points >> 18 }));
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
              inside = InsideByNearestNormal(mesh, bvh, p, hint, nearest);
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

bool vtkShapeSimExactDistance::ComputeOccupancy(const int dims[3],
  const double origin[3],
  double h,
  unsigned char* inside)
{
  this->NumberOfInconsistentLines = 0;
  this->NumberOfNormalSigns = 0;
  Mesh mesh;
  ExtractTriangles(this->Surface, mesh);
  if (mesh.Triangles.empty())
  {
    return false;
  }
  const vtkIdType total = static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2];
  if (this->SignByWindingNumber)
  {
    vtkNew<vtkShapeSimWindingNumber> winding;
    winding->SetTriangles(static_cast<int64_t>(mesh.Points.size()),
      mesh.Points.front().data(),
      static_cast<int64_t>(mesh.Triangles.size()),
      mesh.Triangles.front().data());
    winding->ComputeOccupancy(dims, origin, h, inside);
    return true;
  }
  std::vector<int8_t> votes(total, 0);
  int axes[3] = { 0, 1, 2 };
  std::stable_sort(axes, axes + 3, [&](int a, int b) { return dims[a] > dims[b]; });
  for (int k = 0; k < 3; ++k)
  {
    this->NumberOfInconsistentLines += VoteAlongAxis(mesh, axes[k], dims, origin, h, votes.data());
    if (k == 0 && this->SurfaceClosed && this->NumberOfInconsistentLines == 0)
    {
      break; // every other line would vote the same
    }
  }
  std::vector<vtkIdType> ties;
  for (vtkIdType i = 0; i < total; ++i)
  {
    inside[i] = votes[i] > 0 ? 1 : 0;
    if (votes[i] == 0)
    {
      ties.push_back(i);
    }
  }
  if (!ties.empty())
  {
    // Only ties need the tree (surfaces with holes).
    vtkShapeSimTriangleBVH bvh;
    bvh.Build(mesh.Points, mesh.Triangles);
    int64_t hint = -1;
    for (const vtkIdType i : ties)
    {
      const vtkIdType row = i / dims[0];
      const Vec3 p = { origin[0] + (i % dims[0]) * h,
        origin[1] + (row % dims[1]) * h,
        origin[2] + (row / dims[1]) * h };
      int64_t nearest;
      bvh.ClosestTriangle(p, hint, nearest);
      hint = nearest;
      inside[i] = InsideByNearestNormal(mesh, bvh, p, hint, nearest) ? 1 : 0;
    }
    this->NumberOfNormalSigns = static_cast<long long>(ties.size());
  }
  return true;
}

bool vtkShapeSimExactDistance::ComputeAtPoints(vtkPoints* points, vtkDoubleArray* values)
{
  this->NumberOfInconsistentLines = 0;
  this->NumberOfNormalSigns = 0;
  Mesh mesh;
  ExtractTriangles(this->Surface, mesh);
  if (mesh.Triangles.empty() || !points || !values)
  {
    return false;
  }
  const vtkIdType n = points->GetNumberOfPoints();
  std::vector<Vec3> queries(n);
  for (vtkIdType i = 0; i < n; ++i)
  {
    points->GetPoint(i, queries[i].data());
  }
  values->SetNumberOfComponents(1);
  values->SetNumberOfTuples(n);
  double* result = values->GetPointer(0);

  // Signs first (positive inside), the tree built meanwhile as in Compute.
  std::vector<int8_t> votes(n, 0);
  std::atomic<long long> inconsistent(0);
  auto vote = [&]()
  {
    if (this->SignByWindingNumber)
    {
      vtkNew<vtkShapeSimWindingNumber> winding;
      winding->SetTriangles(static_cast<int64_t>(mesh.Points.size()),
        mesh.Points.front().data(),
        static_cast<int64_t>(mesh.Triangles.size()),
        mesh.Triangles.front().data());
      std::vector<double> w(n);
      winding->EvaluatePoints(n, queries.front().data(), w.data());
      for (vtkIdType i = 0; i < n; ++i)
      {
        votes[i] = w[i] > 0.5 ? 1 : -1;
      }
      return;
    }
    PointLineCrossings lines[3];
    for (int axis = 0; axis < 3; ++axis)
    {
      lines[axis].Build(mesh, axis);
    }
    vtkSMPTools::For(0,
      n,
      [&](vtkIdType begin, vtkIdType end)
      {
        long long localInconsistent = 0;
        for (vtkIdType i = begin; i < end; ++i)
        {
          int sum = 0;
          for (int axis = 0; axis < 3; ++axis)
          {
            int total, below;
            lines[axis].Count(mesh, queries[i], total, below);
            sum += LineVote(below, total);
            localInconsistent += total % 2;
            if (axis == 0 && this->SurfaceClosed && total % 2 == 0)
            {
              break; // every other line would vote the same
            }
          }
          votes[i] = static_cast<int8_t>(sum);
        }
        inconsistent += localInconsistent;
      });
  };
  vtkShapeSimTriangleBVH bvh;
  BuildTreeWhileVoting(bvh, mesh, vote);

  std::atomic<long long> normalSigns(0);
  const double cutOff2 = this->MaximumDistance * this->MaximumDistance;
  // Eight consecutive points a search (a surface's points come in runs of
  // neighbours), where no vote ties (as in Compute).
  if (this->Bricks && vtkShapeSimTriangleBVH::HasPacketQueries() &&
      std::find(votes.begin(), votes.end(), 0) == votes.end())
  {
    const vtkIdType packets = (n + 7) / 8;
    vtkSMPTools::For(0,
      packets,
      [&](vtkIdType begin, vtkIdType end)
      {
        int64_t hints[8] = { -1, -1, -1, -1, -1, -1, -1, -1 };
        for (vtkIdType packet = begin; packet < end; ++packet)
        {
          // The last packet repeats its last point.
          Vec3 p[8];
          vtkIdType index[8];
          for (int l = 0; l < 8; ++l)
          {
            index[l] = std::min(8 * packet + l, n - 1);
            p[l] = queries[index[l]];
          }
          double d[8];
          SearchEight(bvh, p, hints, cutOff2, this->MaximumDistance, d);
          for (int l = 0; l < 8; ++l)
          {
            result[index[l]] = votes[index[l]] > 0 ? -d[l] : d[l];
          }
        }
      });
    this->NumberOfInconsistentLines = inconsistent.load();
    return true;
  }
  vtkSMPTools::For(0,
    n,
    [&](vtkIdType begin, vtkIdType end)
    {
      long long localNormalSigns = 0;
      int64_t hint = -1; // a surface's points come in runs of neighbours
      for (vtkIdType i = begin; i < end; ++i)
      {
        int64_t nearest;
        const double d =
          std::min(std::sqrt(bvh.ClosestTriangle(queries[i], hint, cutOff2, nearest)),
            this->MaximumDistance);
        if (nearest >= 0)
        {
          hint = nearest;
        }
        bool inside = votes[i] > 0;
        if (votes[i] == 0)
        {
          inside = InsideByNearestNormal(mesh, bvh, queries[i], hint, nearest);
          ++localNormalSigns;
        }
        result[i] = inside ? -d : d;
      }
      normalSigns += localNormalSigns;
    });
  this->NumberOfInconsistentLines = inconsistent.load();
  this->NumberOfNormalSigns = normalSigns.load();
  return true;
}

void vtkShapeSimExactDistance::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Surface: " << this->Surface.Get() << "\n";
  os << indent << "SurfaceClosed: " << this->SurfaceClosed << "\n";
  os << indent << "SignByWindingNumber: " << this->SignByWindingNumber << "\n";
  os << indent << "Bricks: " << this->Bricks << "\n";
  os << indent << "MaximumDistance: " << this->MaximumDistance << "\n";
  os << indent << "Piece: " << this->Piece << " of " << this->NumberOfPieces << "\n";
  os << indent << "NumberOfInconsistentLines: " << this->NumberOfInconsistentLines << "\n";
  os << indent << "NumberOfNormalSigns: " << this->NumberOfNormalSigns << "\n";
}
