// One-thread timing of the tree searches over every point of a field's grid,
// the field's own brick order and hints (vtkShapeSimExactDistance::Compute),
// and a bitwise check of each distance against the field `shapesim sdf`
// wrote. Run by hand, not a ctest test:
//
//   build/bin/BenchmarkTriangleBVH MESH.ply FIELD.vti [--repeats N] [--lanes 1,8,16]
//       [--brick X,Y,Z]   (another brick shape of the packets' points, X Y Z = lanes)
//
// Prints the tree's build time (wall: it is threaded), per search width the
// least and the median thread CPU time of the repeats (one thread) and the
// number of values that differ from |field| (must be 0).
#include "vtkShapeSimTriangleBVH.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPLYReader.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkXMLImageDataReader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

namespace
{
using Vec3 = vtkShapeSimTriangleBVH::Vec3;

double WallSeconds()
{
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double ThreadSeconds()
{
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Every grid point's distance (double, unsigned) by searches of `lanes`
// points, in the field's order: rows of bricks along x, each lane starting
// from the nearest triangle of the same lane in the previous brick.
void Field(const vtkShapeSimTriangleBVH& bvh,
  const int dims[3],
  const double origin[3],
  double h,
  int lanes,
  const int brick[3],
  std::vector<double>& out)
{
  out.assign(static_cast<size_t>(dims[0]) * dims[1] * dims[2], 0.0);
  if (lanes == 1)
  {
    int64_t rowHint = -1;
    for (int k = 0; k < dims[2]; ++k)
    {
      for (int j = 0; j < dims[1]; ++j)
      {
        int64_t hint = rowHint;
        for (int i = 0; i < dims[0]; ++i)
        {
          const Vec3 p = { origin[0] + i * h, origin[1] + j * h, origin[2] + k * h };
          int64_t nearest;
          const double d2 =
            bvh.ClosestTriangle(p, hint, std::numeric_limits<double>::infinity(), nearest);
          if (nearest >= 0)
          {
            hint = nearest;
          }
          if (i == 0)
          {
            rowHint = hint;
          }
          out[i + dims[0] * (j + static_cast<size_t>(dims[1]) * k)] = std::sqrt(d2);
        }
      }
    }
    return;
  }
  // The field's bricks (vtkShapeSimExactDistance::Compute): for sixteen
  // lanes one grid plane thick and 4 x 4 across, in rows along the axis
  // whose length is farthest from a multiple of 4 (x on a tie); for eight
  // 2 x 2 x 2 in rows along x. --brick X,Y,Z asks for other bricks, in rows
  // along x.
  const int hi[3] = { dims[0], dims[1], dims[2] };
  int m = 0;
  int width[3] = { 2, 2, 2 };
  if (brick[0] * brick[1] * brick[2] == lanes)
  {
    std::copy(brick, brick + 3, width);
  }
  else if (lanes == 16)
  {
    double most = -1.0;
    for (int a = 0; a < 3; ++a)
    {
      const double waste = static_cast<double>((hi[a] + 3) / 4 * 4 - hi[a]) / std::max(1, hi[a]);
      if (waste > most)
      {
        most = waste;
        m = a;
      }
    }
    width[0] = width[1] = width[2] = 4;
    width[m] = 1;
  }
  const int u = m == 0 ? 1 : 0, v = m == 2 ? 1 : 2;
  const int bricksM = (hi[m] + width[m] - 1) / width[m];
  const int bricksU = (hi[u] + width[u] - 1) / width[u];
  const int rows = bricksU * ((hi[v] + width[v] - 1) / width[v]);
  int64_t rowHints[16];
  std::fill(rowHints, rowHints + 16, -1);
  for (int row = 0; row < rows; ++row)
  {
    int corner[3];
    corner[u] = width[u] * (row % bricksU);
    corner[v] = width[v] * (row / bricksU);
    int64_t hints[16];
    std::copy(rowHints, rowHints + lanes, hints);
    for (int b = 0; b < bricksM; ++b)
    {
      corner[m] = width[m] * b;
      Vec3 p[16];
      size_t index[16];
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
        index[l] = g[0] + dims[0] * (g[1] + static_cast<size_t>(dims[1]) * g[2]);
      }
      double d2[16];
      int64_t nearest[16];
      if (lanes == 16)
      {
        bvh.ClosestTriangles16(p, hints, std::numeric_limits<double>::infinity(), d2, nearest);
      }
      else
      {
        bvh.ClosestTriangles8(p, hints, std::numeric_limits<double>::infinity(), d2, nearest);
      }
      for (int l = 0; l < lanes; ++l)
      {
        out[index[l]] = std::sqrt(d2[l]);
        if (nearest[l] >= 0)
        {
          hints[l] = nearest[l];
        }
      }
      if (b == 0)
      {
        std::copy(hints, hints + lanes, rowHints);
      }
    }
  }
}
}

int main(int argc, char* argv[])
{
  if (argc < 3)
  {
    std::fprintf(stderr,
      "usage: %s MESH.ply FIELD.vti [--repeats N] [--lanes 1,8,16] [--brick X,Y,Z]\n",
      argv[0]);
    return 2;
  }
  int repeats = 5;
  int brick[3] = { 0, 0, 0 };
  std::vector<int> widths = { 16, 8 };
  for (int a = 3; a + 1 < argc; a += 2)
  {
    const std::string option = argv[a];
    if (option == "--repeats")
    {
      repeats = std::max(1, std::atoi(argv[a + 1]));
    }
    else if (option == "--brick")
    {
      std::sscanf(argv[a + 1], "%d,%d,%d", &brick[0], &brick[1], &brick[2]);
    }
    else if (option == "--lanes")
    {
      widths.clear();
      for (const char* s = argv[a + 1]; *s;)
      {
        char* end;
        widths.push_back(static_cast<int>(std::strtol(s, &end, 10)));
        s = *end == ',' ? end + 1 : end;
        if (end == s && *s)
        {
          break;
        }
      }
    }
  }
  vtkNew<vtkPLYReader> mesh;
  mesh->SetFileName(argv[1]);
  mesh->Update();
  vtkPolyData* surface = mesh->GetOutput();
  std::vector<Vec3> points(surface->GetNumberOfPoints());
  for (vtkIdType i = 0; i < surface->GetNumberOfPoints(); ++i)
  {
    surface->GetPoint(i, points[i].data());
  }
  std::vector<std::array<int64_t, 3>> triangles;
  auto cells = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
  for (cells->GoToFirstCell(); !cells->IsDoneWithTraversal(); cells->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    cells->GetCurrentCell(n, ids);
    for (vtkIdType k = 1; k + 1 < n; ++k)
    {
      triangles.push_back({ ids[0], ids[k], ids[k + 1] });
    }
  }
  vtkNew<vtkXMLImageDataReader> field;
  field->SetFileName(argv[2]);
  field->Update();
  vtkImageData* image = field->GetOutput();
  vtkDataArray* values = image->GetPointData()->GetScalars();
  if (triangles.empty() || !values)
  {
    std::fprintf(stderr, "cannot read %s or %s\n", argv[1], argv[2]);
    return 1;
  }
  int dims[3];
  double origin[3], spacing[3];
  image->GetDimensions(dims);
  image->GetOrigin(origin);
  image->GetSpacing(spacing);

  vtkShapeSimTriangleBVH bvh;
  // The build is threaded (vtkSMPTools): wall time.
  double t0 = WallSeconds();
  bvh.Build(points, triangles);
  const double first = WallSeconds() - t0;
  // Again, warm (the first build also pays for its memory's page faults).
  double again = 0.0;
  for (int r = 0; r < 5; ++r)
  {
    vtkShapeSimTriangleBVH other;
    t0 = WallSeconds();
    other.Build(points, triangles);
    again = r == 0 ? WallSeconds() - t0 : std::min(again, WallSeconds() - t0);
  }
  std::printf(
    "%lld triangles, grid %dx%dx%d, build %.4f s wall (first), %.4f s (least of 5 more)\n",
    static_cast<long long>(triangles.size()),
    dims[0],
    dims[1],
    dims[2],
    first,
    again);
  std::vector<double> out;
  for (const int lanes : widths)
  {
    if ((lanes == 8 && !vtkShapeSimTriangleBVH::HasPacketQueries()) ||
        (lanes == 16 && !vtkShapeSimTriangleBVH::HasWidePacketQueries()) ||
        (lanes != 1 && lanes != 8 && lanes != 16))
    {
      std::printf("lanes %d: not available\n", lanes);
      continue;
    }
    std::vector<double> times;
    for (int r = 0; r < repeats; ++r)
    {
      t0 = ThreadSeconds();
      Field(bvh, dims, origin, spacing[0], lanes, brick, out);
      times.push_back(ThreadSeconds() - t0);
    }
    long long differ = 0;
    for (size_t i = 0; i < out.size(); ++i)
    {
      differ += static_cast<float>(out[i]) != std::abs(static_cast<float>(values->GetTuple1(i)));
    }
    std::sort(times.begin(), times.end());
    std::printf("lanes %2d: min %.4f s median %.4f s (%d repeats), %lld values differ\n",
      lanes,
      times.front(),
      times[times.size() / 2],
      repeats,
      differ);
  }
  return 0;
}
