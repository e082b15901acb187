// Crossings of a grid's lines along one axis with triangles, counted
// watertight: where a line passes through an edge or a vertex shared by
// several triangles exactly one of them counts (rasterisation's top-left rule
// in the plane across the lines), so a closed surface gives every line an
// even number of crossings. Each crossing keeps the side the triangle faces
// along the line. Shared by the parity votes of vtkShapeSimExactDistance and
// the crossing walk of vtkShapeSimWindingNumber::ComputeOccupancy, so both
// count the same crossings. Private to the module (not wrapped).
#ifndef vtkShapeSimGridLineCrossings_h
#define vtkShapeSimGridLineCrossings_h

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

class vtkShapeSimGridLineCrossings
{
public:
  struct Crossing
  {
    int Line;        // index of the line along u within its slab
    double Position; // coordinate along the axis
    int Orientation; // +1 where the triangle's normal has a positive axis component
  };

  // Lines along `axis` through origin + (i, j, k) h; u = axis + 1 and v =
  // axis + 2 (mod 3) index them. `corner(t, k)` is a const double* to corner
  // k of triangle t.
  template <typename Corner>
  void Build(int64_t numberOfTriangles,
    const Corner& corner,
    int axis,
    const int dims[3],
    const double origin[3],
    double h)
  {
    this->Axis = axis;
    this->U = (axis + 1) % 3;
    this->V = (axis + 2) % 3;
    this->NumberOfLinesU = dims[this->U];
    this->H = h;
    this->OriginU = origin[this->U];
    this->OriginV = origin[this->V];
    const int nv = dims[this->V];
    // Triangles by the v index of the grid lines they may cover: [floor, ceil]
    // of the box's ends in grid units already includes a line on the box's
    // boundary under any rounding of the division; the exact test decides.
    this->Buckets.assign(nv, {});
    for (int64_t t = 0; t < numberOfTriangles; ++t)
    {
      double lo = corner(t, 0)[this->V], hi = lo;
      for (int k = 1; k < 3; ++k)
      {
        lo = std::min(lo, corner(t, k)[this->V]);
        hi = std::max(hi, corner(t, k)[this->V]);
      }
      const int i0 = std::max(0, static_cast<int>(std::floor((lo - this->OriginV) / h)));
      const int i1 = std::min(nv - 1, static_cast<int>(std::ceil((hi - this->OriginV) / h)));
      for (int i = i0; i <= i1; ++i)
      {
        this->Buckets[i].push_back(t);
      }
    }
  }

  int GetNumberOfSlabs() const { return static_cast<int>(this->Buckets.size()); }

  // The crossings of the lines of slab `iv`, sorted by line, then position.
  template <typename Corner>
  void Collect(int iv, const Corner& corner, std::vector<Crossing>& crossings) const
  {
    crossings.clear();
    const double qv = this->OriginV + iv * this->H;
    for (const int64_t t : this->Buckets[iv])
    {
      double p[3][2], w[3];
      const int orientation = this->Project(corner, t, p, w);
      if (orientation == 0)
      {
        continue; // parallel to the lines: its neighbours are crossed instead
      }
      const double ulo = std::min({ p[0][0], p[1][0], p[2][0] });
      const double uhi = std::max({ p[0][0], p[1][0], p[2][0] });
      const int i0 = std::max(0, static_cast<int>(std::floor((ulo - this->OriginU) / this->H)));
      const int i1 =
        std::min(this->NumberOfLinesU - 1, static_cast<int>(std::ceil((uhi - this->OriginU) / this->H)));
      for (int iu = i0; iu <= i1; ++iu)
      {
        const double q[2] = { this->OriginU + iu * this->H, qv };
        double position;
        if (Crosses(p, w, q, position))
        {
          crossings.push_back({ iu, position, orientation });
        }
      }
    }
    std::sort(crossings.begin(),
      crossings.end(),
      [](const Crossing& a, const Crossing& b)
      { return a.Line < b.Line || (a.Line == b.Line && a.Position < b.Position); });
  }

  // Triangle t projected across lines along `axis` (u = axis + 1, v = axis + 2
  // mod 3): p its corners' (u, v), counter-clockwise, w their axis
  // coordinates. Returns the side it faces along the axis (+1 where its
  // normal has a positive axis component), 0 when it is parallel to the lines.
  template <typename Corner>
  static int Project(const Corner& corner, int64_t t, int axis, double p[3][2], double w[3])
  {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int k = 0; k < 3; ++k)
    {
      const double* x = corner(t, k);
      p[k][0] = x[u];
      p[k][1] = x[v];
      w[k] = x[axis];
    }
    const double area = EdgeFunction(p[1], p[2], p[0]);
    if (area == 0.0)
    {
      return 0;
    }
    // Counter-clockwise in (u, v), so the tie rule sees shared edges reversed.
    if (area < 0.0)
    {
      std::swap(p[1], p[2]);
      std::swap(w[1], w[2]);
    }
    return area > 0.0 ? 1 : -1;
  }

  // Whether the line through q (in the plane across the lines) crosses the
  // projected triangle (p, w) of Project(), counted watertight, and where
  // along the axis. The one crossing test of every line, on a grid or not.
  static bool Crosses(const double p[3][2], const double w[3], const double q[2], double& position)
  {
    const double e0 = EdgeFunction(p[0], p[1], q);
    const double e1 = EdgeFunction(p[1], p[2], q);
    const double e2 = EdgeFunction(p[2], p[0], q);
    if (!(Covers(e0, p[0], p[1]) && Covers(e1, p[1], p[2]) && Covers(e2, p[2], p[0])))
    {
      return false;
    }
    const double sum = e0 + e1 + e2;
    position = sum > 0.0 ? (e1 * w[0] + e2 * w[1] + e0 * w[2]) / sum : w[0];
    return true;
  }

private:
  template <typename Corner>
  int Project(const Corner& corner, int64_t t, double p[3][2], double w[3]) const
  {
    return Project(corner, t, this->Axis, p, w);
  }

  // Twice the signed area of (q, p0, p1) in the (u, v) plane: positive when q
  // is left of p0 -> p1. Written so that swapping p0 and p1 negates it
  // exactly, which makes the tie rule count a line through a shared edge once.
  static double EdgeFunction(const double* p0, const double* p1, const double* q)
  {
    return (p0[0] - q[0]) * (p1[1] - q[1]) - (p0[1] - q[1]) * (p1[0] - q[0]);
  }
  // Rasterisation's top-left rule: of an edge and its reverse exactly one
  // owns the points on it.
  static bool OwnsEdge(const double* p0, const double* p1)
  {
    const double du = p1[0] - p0[0], dv = p1[1] - p0[1];
    return dv < 0.0 || (dv == 0.0 && du < 0.0);
  }
  static bool Covers(double e, const double* p0, const double* p1)
  {
    return e > 0.0 || (e == 0.0 && OwnsEdge(p0, p1));
  }

  int Axis = 0, U = 1, V = 2;
  int NumberOfLinesU = 0;
  double H = 1.0, OriginU = 0.0, OriginV = 0.0;
  std::vector<std::vector<int64_t>> Buckets;
};

#endif
