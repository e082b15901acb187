#include "vtkShapeSimSurfaceValidator.h"
#include "vtkShapeSimTriangles.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimHoleFiller.h"
#include "vtkShapeSimWindingNumber.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStaticPointLocator.h"
#include "vtkStringArray.h"
#include "vtkTriangleFilter.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <vector>

vtkStandardNewMacro(vtkShapeSimSurfaceValidator);

namespace
{
using Vec3 = Eigen::Vector3d;
using Triangle = std::array<vtkIdType, 3>;

// The surface cannot be used; the text is the one-line defect.
struct Refusal : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

std::string Format(double value)
{
  std::ostringstream out;
  out.precision(4);
  out << value;
  return out.str();
}

class UnionFind
{
public:
  explicit UnionFind(size_t n)
    : Parent(n)
  {
    std::iota(this->Parent.begin(), this->Parent.end(), 0);
  }
  size_t Find(size_t x)
  {
    while (this->Parent[x] != x)
    {
      x = this->Parent[x] = this->Parent[this->Parent[x]];
    }
    return x;
  }
  void Unite(size_t a, size_t b) { this->Parent[this->Find(a)] = this->Find(b); }

private:
  std::vector<size_t> Parent;
};

// Union-find that also keeps, per element, whether it must be flipped relative
// to its root: the orientation constraints of shared edges are parities.
class ParityUnionFind
{
public:
  explicit ParityUnionFind(size_t n)
    : Parent(n)
    , Parity(n, 0)
  {
    std::iota(this->Parent.begin(), this->Parent.end(), 0);
  }
  std::pair<size_t, int> Find(size_t x)
  {
    int parity = 0;
    size_t root = x;
    while (this->Parent[root] != root)
    {
      parity ^= this->Parity[root];
      root = this->Parent[root];
    }
    // Path compression, keeping parities relative to the root.
    int running = parity;
    while (this->Parent[x] != root && x != root)
    {
      const size_t next = this->Parent[x];
      const int own = this->Parity[x];
      this->Parent[x] = root;
      this->Parity[x] = running;
      running ^= own;
      x = next;
    }
    return { root, parity };
  }
  // Requires parity(a) ^ parity(b) == relation; false on a contradiction.
  bool Unite(size_t a, size_t b, int relation)
  {
    auto [ra, pa] = this->Find(a);
    auto [rb, pb] = this->Find(b);
    if (ra == rb)
    {
      return (pa ^ pb) == relation;
    }
    this->Parent[ra] = rb;
    this->Parity[ra] = pa ^ pb ^ relation;
    return true;
  }

private:
  std::vector<size_t> Parent;
  std::vector<int> Parity;
};

// One use of an undirected edge (A < B) by a face; Forward when the face runs A->B.
struct EdgeUse
{
  vtkIdType A, B;
  vtkIdType Face;
  bool Forward;
};

// Into `uses`, reusing its storage and that of the two bucket vectors: a fresh
// block costs a page fault per 4 KiB, more than the sort (13 us a page on the
// project's VM).
void BuildEdgeUses(const std::vector<Triangle>& triangles,
  std::vector<EdgeUse>& uses,
  std::vector<vtkIdType>& start,
  std::vector<vtkIdType>& next)
{
  // Ordered by (A, B, Face): a counting sort by A (faces in order, so each
  // bucket is already by face), then each small bucket by B. About 3x less
  // than one comparison sort of all uses on a 35k-face bone.
  vtkIdType largest = -1;
  for (const Triangle& t : triangles)
  {
    largest = std::max({ largest, t[0], t[1], t[2] });
  }
  start.assign(static_cast<size_t>(largest + 2), 0);
  size_t count = 0;
  for (const Triangle& t : triangles)
  {
    for (int k = 0; k < 3; ++k)
    {
      const vtkIdType u = t[k], v = t[(k + 1) % 3];
      if (u != v)
      {
        ++start[static_cast<size_t>(std::min(u, v)) + 1];
        ++count;
      }
    }
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  uses.resize(count); // every entry is written below
  next.assign(start.begin(), start.end() - 1);
  for (size_t f = 0; f < triangles.size(); ++f)
  {
    const Triangle& t = triangles[f];
    for (int k = 0; k < 3; ++k)
    {
      const vtkIdType u = t[k], v = t[(k + 1) % 3];
      if (u != v)
      {
        const vtkIdType a = std::min(u, v);
        uses[static_cast<size_t>(next[a]++)] = {
          a, std::max(u, v), static_cast<vtkIdType>(f), u < v
        };
      }
    }
  }
  // Stably (equal B keep their face order); insertion for the usual few.
  const auto byB = [](const EdgeUse& x, const EdgeUse& y) { return x.B < y.B; };
  for (size_t a = 0; a + 1 < start.size(); ++a)
  {
    const auto first = uses.begin() + start[a], last = uses.begin() + start[a + 1];
    if (last - first > 32)
    {
      std::stable_sort(first, last, byB);
      continue;
    }
    for (auto i = first + 1; i < last; ++i)
    {
      const EdgeUse use = *i;
      auto j = i;
      for (; j > first && byB(use, *(j - 1)); --j)
      {
        *j = *(j - 1);
      }
      *j = use;
    }
  }
}

// Calls function(first, last) for each run of uses of one undirected edge.
template<typename Function>
void ForEachEdge(const std::vector<EdgeUse>& uses, Function&& function)
{
  size_t i = 0;
  while (i < uses.size())
  {
    size_t j = i + 1;
    while (j < uses.size() && uses[j].A == uses[i].A && uses[j].B == uses[i].B)
    {
      ++j;
    }
    function(i, j);
    i = j;
  }
}

// `uses` = BuildEdgeUses(triangles).
bool IsWatertight(const std::vector<Triangle>& triangles, const std::vector<EdgeUse>& uses)
{
  for (const auto& t : triangles)
  {
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0])
    {
      return false;
    }
  }
  bool watertight = !uses.empty();
  ForEachEdge(uses,
    [&](size_t first, size_t last)
    {
      if (last - first != 2 || uses[first].Forward == uses[first + 1].Forward)
      {
        watertight = false;
      }
    });
  return watertight;
}

double SignedVolume(const std::vector<Vec3>& p, const Triangle& t, const Vec3& reference)
{
  return (p[t[0]] - reference).dot((p[t[1]] - reference).cross(p[t[2]] - reference)) / 6.0;
}

double Area(const std::vector<Vec3>& p, const Triangle& t)
{
  return 0.5 * (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]).norm();
}

// Generalised winding number of `q` with respect to the triangles `faces`
// (van Oosterom & Strackee solid angles): about +-1 inside a closed surface, 0 outside.
double WindingNumber(const std::vector<Vec3>& p,
  const std::vector<Triangle>& triangles,
  const std::vector<vtkIdType>& faces,
  const Vec3& q)
{
  double total = 0.0;
  for (vtkIdType f : faces)
  {
    const Vec3 a = p[triangles[f][0]] - q, b = p[triangles[f][1]] - q, c = p[triangles[f][2]] - q;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    total += 2.0 * std::atan2(numerator, denominator);
  }
  return total / (4.0 * M_PI);
}

// Splits a closed boundary walk that visits a vertex more than once (holes
// touching at a vertex) into cycles that visit each vertex once.
std::vector<std::vector<vtkIdType>> SimpleLoops(const std::vector<vtkIdType>& walk)
{
  std::vector<std::vector<vtkIdType>> loops;
  std::vector<vtkIdType> stack;
  std::unordered_map<vtkIdType, size_t> position;
  for (vtkIdType v : walk)
  {
    const auto it = position.find(v);
    if (it == position.end())
    {
      position.emplace(v, stack.size());
      stack.push_back(v);
      continue;
    }
    // The part after v's first visit closes at v: a cycle of its own.
    std::vector<vtkIdType> loop(
      stack.begin() + static_cast<std::ptrdiff_t>(it->second), stack.end());
    for (size_t k = it->second + 1; k < stack.size(); ++k)
    {
      position.erase(stack[k]);
    }
    stack.resize(it->second + 1);
    loops.push_back(std::move(loop));
  }
  if (!stack.empty())
  {
    loops.push_back(std::move(stack));
  }
  return loops;
}

// Pieces up to this many faces get exact winding numbers where only a few
// (<= 128) are needed: cheaper than building a tree.
constexpr size_t ExactWindingFaces = size_t(1) << 14;

struct Parameters
{
  double MergeTolerance;
  double MaxHolePerimeterFraction;
  double MaxDebrisAreaFraction;
  double MaxDebrisVolumeFraction;
  double MinDebrisDistanceFraction;
  bool WindingNumberFallback;
  int OccupancyResolution;
  bool FillLargeHoles;
  double MaxFilledAreaFraction;
};

class Validation
{
public:
  Validation(const Parameters& parameters, vtkShapeSimSurfaceReport& report)
    : Options(parameters)
    , Report(report)
  {
  }

  std::vector<Vec3> Points;
  std::vector<Triangle> Triangles;
  std::vector<vtkIdType> ComponentOfFace;
  // Not certified closed: inside/outside (and the volume) by winding number.
  bool UseWindingNumber = false;
  // Moments of {w > 1/2} (with Report.Volume), kept on the output.
  double OccupancyCentroid[3] = { 0, 0, 0 };
  double OccupancyInertia[9] = { 0 };

  void Run(vtkPolyData* input);

private:
  void AddDefect(const std::string& kind, vtkIdType count, const std::string& action)
  {
    this->Report.Defects.push_back({ kind, count, action });
  }
  void Load(vtkPolyData* input);
  void MergePoints();
  void RemoveDegenerateFaces();
  void RemoveDuplicateFaces();
  void CheckManifoldness();
  void MakeOrientationConsistent();
  void CloseHoles();
  void CheckClosed();
  void RemoveFarDebris();
  void OrientComponents();
  double WindingJump(const std::vector<vtkIdType>& faces);
  void FindOverlaps(const std::vector<std::vector<vtkIdType>>& units,
    const std::vector<double>& unitVolume,
    const std::vector<char>& unitCavity,
    const std::vector<Eigen::AlignedBox3d>& boxes);
  void VolumeByWindingNumber();
  std::vector<std::vector<vtkIdType>> Components();
  void RemoveUnusedPoints();
  // BuildEdgeUses(Triangles), sorted once and rebuilt only when the
  // triangles changed since (compared by content, which costs far less than
  // the sort and cannot be forgotten by a pass that edits them). Shared, so
  // a pass may keep it while another rebuilds it.
  std::shared_ptr<const std::vector<EdgeUse>> EdgeUses();
  std::shared_ptr<std::vector<EdgeUse>> CachedUses;
  std::vector<Triangle> CachedTriangles;
  bool HaveCachedUses = false;
  std::vector<vtkIdType> BucketStart, BucketNext;
  // Components() of the triangles of EdgeUses() rebuild number
  // ComponentsGeneration (0: none yet).
  unsigned long long EdgeUsesGeneration = 0;
  unsigned long long ComponentsGeneration = 0;
  std::vector<std::vector<vtkIdType>> CachedComponents;
  std::vector<vtkIdType> CachedComponentOfFace;

  Parameters Options;
  vtkShapeSimSurfaceReport& Report;
  double Diagonal = 0.0;
  Vec3 Centre = Vec3::Zero();
};

std::shared_ptr<const std::vector<EdgeUse>> Validation::EdgeUses()
{
  if (!this->HaveCachedUses || this->CachedTriangles != this->Triangles)
  {
    // Rebuilt in place unless a pass still holds the old uses.
    if (!this->CachedUses || this->CachedUses.use_count() > 1)
    {
      this->CachedUses = std::make_shared<std::vector<EdgeUse>>();
    }
    BuildEdgeUses(this->Triangles, *this->CachedUses, this->BucketStart, this->BucketNext);
    this->CachedTriangles = this->Triangles;
    this->HaveCachedUses = true;
    ++this->EdgeUsesGeneration;
  }
  return this->CachedUses;
}

void Validation::Load(vtkPolyData* input)
{
  vtkSmartPointer<vtkPolyData> surface = input;
  if (!vtkShapeSimTriangles::HasOnlyTriangles(input))
  {
    vtkNew<vtkTriangleFilter> triangulate;
    triangulate->SetInputData(input);
    triangulate->PassLinesOff();
    triangulate->PassVertsOff();
    triangulate->Update();
    surface = triangulate->GetOutput();
  }
  const vtkIdType n = surface->GetNumberOfPoints();
  this->Points.resize(n);
  for (vtkIdType i = 0; i < n; ++i)
  {
    surface->GetPoint(i, this->Points[i].data());
    if (!this->Points[i].allFinite())
    {
      throw Refusal("non-finite coordinate (NaN or inf) at point " + std::to_string(i));
    }
  }
  if (surface->GetPolys())
  {
    auto it = vtk::TakeSmartPointer(surface->GetPolys()->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType size;
      const vtkIdType* ids;
      it->GetCurrentCell(size, ids);
      for (vtkIdType k = 0; k < size; ++k)
      {
        if (ids[k] < 0 || ids[k] >= n)
        {
          throw Refusal("face " + std::to_string(it->GetCurrentCellId()) +
                        " refers to a point that does not exist");
        }
      }
      this->Triangles.push_back({ ids[0], ids[1], ids[2] });
    }
  }
  this->Report.InputPoints = n;
  this->Report.InputFaces = static_cast<vtkIdType>(this->Triangles.size());
  if (this->Triangles.empty())
  {
    throw Refusal(input->GetNumberOfLines() > 0 ? "lines but no faces: cannot enclose a volume"
                                                : "no faces: cannot enclose a volume");
  }
  Eigen::AlignedBox3d box;
  for (const auto& t : this->Triangles)
  {
    for (vtkIdType id : t)
    {
      box.extend(this->Points[id]);
    }
  }
  this->Diagonal = box.diagonal().norm();
  this->Centre = box.center();
  if (!(this->Diagonal > 0.0))
  {
    throw Refusal("all points coincide: cannot enclose a volume");
  }
}

void Validation::MergePoints()
{
  // Only the points faces use, ranked in the order faces first use them (the
  // order vtkCleanPolyData gives its output).
  constexpr vtkIdType unset = -1;
  std::vector<vtkIdType> rank(this->Points.size(), unset);
  vtkNew<vtkPoints> used;
  used->SetDataTypeToDouble();
  used->Allocate(static_cast<vtkIdType>(this->Points.size()));
  for (const auto& t : this->Triangles)
  {
    for (vtkIdType id : t)
    {
      if (rank[id] == unset)
      {
        rank[id] = used->InsertNextPoint(this->Points[id].data());
      }
    }
  }
  const vtkIdType usedPoints = used->GetNumberOfPoints();
  vtkNew<vtkPolyData> cloud;
  cloud->SetPoints(used);

  const double tolerance = this->Options.MergeTolerance * this->Diagonal;
  // Automatic buckets are as many along every axis; on a box that is flat in
  // one axis (a hostile file: one far vertex) they are far narrower than the
  // tolerance there and a query walks (tolerance / width)^2 of them. No
  // bucket narrower than the tolerance, and at most about one a point.
  const double budget = std::max<double>(64.0, static_cast<double>(usedPoints));
  double bounds[6];
  used->GetBounds(bounds);
  int divisions[3];
  for (int a = 0; a < 3; ++a)
  {
    const double extent = bounds[2 * a + 1] - bounds[2 * a];
    const double byTolerance = tolerance > 0 ? extent / tolerance : 1.0;
    divisions[a] = static_cast<int>(std::max(1.0, std::min(byTolerance, 1024.0)));
  }
  while (static_cast<double>(divisions[0]) * divisions[1] * divisions[2] > budget)
  {
    int& largest = *std::max_element(divisions, divisions + 3);
    largest = std::max(1, largest / 2);
  }
  // A static locator visits only the buckets the tolerance ball touches
  // (usually one); vtkPointLocator's insertion visited all 27 neighbours.
  vtkNew<vtkStaticPointLocator> locator;
  locator->SetDataSet(cloud);
  locator->AutomaticOff();
  locator->SetDivisions(divisions);
  locator->BuildLocator();

  // As vtkCleanPolyData merges: a point within the tolerance of one kept
  // before it becomes that point (the earliest such), otherwise it is kept.
  std::vector<vtkIdType> output(static_cast<size_t>(usedPoints), unset);
  std::vector<char> keptHere(static_cast<size_t>(usedPoints), 0);
  std::vector<Vec3> keptPoints;
  keptPoints.reserve(static_cast<size_t>(usedPoints));
  vtkNew<vtkIdList> near;
  double x[3];
  for (vtkIdType p = 0; p < usedPoints; ++p)
  {
    used->GetPoint(p, x);
    locator->FindPointsWithinRadius(tolerance, x, near);
    vtkIdType into = p;
    for (vtkIdType k = 0; k < near->GetNumberOfIds(); ++k)
    {
      const vtkIdType q = near->GetId(k);
      if (q < into && keptHere[q])
      {
        into = q;
      }
    }
    if (into == p)
    {
      keptHere[p] = 1;
      output[p] = static_cast<vtkIdType>(keptPoints.size());
      keptPoints.emplace_back(x[0], x[1], x[2]);
    }
    else
    {
      output[p] = output[into];
    }
  }

  // A face left with a repeated corner collapses and is dropped.
  const size_t faces = this->Triangles.size();
  std::vector<Triangle> kept;
  kept.reserve(faces);
  for (const auto& t : this->Triangles)
  {
    const Triangle m{ output[rank[t[0]]], output[rank[t[1]]], output[rank[t[2]]] };
    if (m[0] != m[1] && m[1] != m[2] && m[2] != m[0])
    {
      kept.push_back(m);
    }
  }

  const vtkIdType unused = static_cast<vtkIdType>(this->Points.size()) - usedPoints;
  const vtkIdType merged = usedPoints - static_cast<vtkIdType>(keptPoints.size());
  const vtkIdType collapsed = static_cast<vtkIdType>(faces - kept.size());
  if (unused > 0)
  {
    this->AddDefect("unused_points", unused, "removed (not part of any face)");
  }
  if (merged > 0)
  {
    this->AddDefect("coincident_points",
      merged,
      "merged (tolerance " + Format(this->Options.MergeTolerance) + " x bounding-box diagonal = " +
        Format(this->Options.MergeTolerance * this->Diagonal) + ")");
  }
  if (collapsed > 0)
  {
    this->AddDefect("degenerate_faces", collapsed, "removed (repeated vertex after merging)");
  }
  this->Points = std::move(keptPoints);
  this->Triangles = std::move(kept);
}

void Validation::RemoveDegenerateFaces()
{
  const size_t before = this->Triangles.size();
  this->Triangles.erase(
    std::remove_if(this->Triangles.begin(),
      this->Triangles.end(),
      [](const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[2] == t[0]; }),
    this->Triangles.end());
  if (this->Triangles.size() != before)
  {
    this->AddDefect("degenerate_faces",
      static_cast<vtkIdType>(before - this->Triangles.size()),
      "removed (repeated vertex)");
  }
  // Zero-area faces with distinct corners close the surface topologically.
  const double threshold = 1e-12 * this->Diagonal * this->Diagonal;
  const auto zeroArea = std::count_if(this->Triangles.begin(),
    this->Triangles.end(),
    [&](const Triangle& t) { return Area(this->Points, t) <= threshold; });
  if (zeroArea > 0)
  {
    this->AddDefect("zero_area_faces",
      zeroArea,
      "kept (removing them would open a crack; they add no volume or area)");
  }
}

void Validation::RemoveDuplicateFaces()
{
  struct Key
  {
    Triangle Sorted;
    bool Even; // the winding, as the parity of the sorting permutation
    size_t Face;
  };
  std::vector<Key> keys;
  keys.reserve(this->Triangles.size());
  for (size_t f = 0; f < this->Triangles.size(); ++f)
  {
    const Triangle& t = this->Triangles[f];
    // Rotate so the smallest id comes first; then the winding is t1 < t2.
    int start = 0;
    for (int k = 1; k < 3; ++k)
    {
      if (t[k] < t[start])
      {
        start = k;
      }
    }
    const vtkIdType a = t[start], b = t[(start + 1) % 3], c = t[(start + 2) % 3];
    keys.push_back({ { a, std::min(b, c), std::max(b, c) }, b < c, f });
  }
  // Component by component: std::array's operators call memcmp, which made
  // this sort a tenth of the validation.
  std::sort(keys.begin(),
    keys.end(),
    [](const Key& x, const Key& y)
    {
      for (int k = 0; k < 3; ++k)
      {
        if (x.Sorted[k] != y.Sorted[k])
        {
          return x.Sorted[k] < y.Sorted[k];
        }
      }
      return x.Face < y.Face;
    });
  std::vector<char> keep(this->Triangles.size(), 1);
  vtkIdType sameWinding = 0, oppositePairs = 0;
  size_t i = 0;
  while (i < keys.size())
  {
    size_t j = i + 1;
    while (j < keys.size() && keys[j].Sorted[0] == keys[i].Sorted[0] &&
           keys[j].Sorted[1] == keys[i].Sorted[1] && keys[j].Sorted[2] == keys[i].Sorted[2])
    {
      ++j;
    }
    if (j - i > 1)
    {
      // Opposite windings cancel pairwise (an internal wall); keep one face of
      // the surplus winding, if any.
      std::vector<size_t> even, odd;
      for (size_t k = i; k < j; ++k)
      {
        (keys[k].Even ? even : odd).push_back(keys[k].Face);
        keep[keys[k].Face] = 0;
      }
      const size_t pairs = std::min(even.size(), odd.size());
      oppositePairs += static_cast<vtkIdType>(pairs);
      const auto& surplus = even.size() > odd.size() ? even : odd;
      if (surplus.size() > pairs)
      {
        keep[surplus[pairs]] = 1;
        sameWinding += static_cast<vtkIdType>(surplus.size() - pairs - 1);
      }
    }
    i = j;
  }
  if (sameWinding + oppositePairs == 0)
  {
    return;
  }
  std::vector<Triangle> kept;
  for (size_t f = 0; f < this->Triangles.size(); ++f)
  {
    if (keep[f])
    {
      kept.push_back(this->Triangles[f]);
    }
  }
  this->Triangles.swap(kept);
  std::string action;
  if (sameWinding > 0)
  {
    action += "removed " + std::to_string(sameWinding) + " repeated copies";
  }
  if (oppositePairs > 0)
  {
    action += std::string(action.empty() ? "" : "; ") + "removed " + std::to_string(oppositePairs) +
              " oppositely wound pairs (internal walls, their volumes cancel)";
  }
  this->AddDefect("duplicate_faces", sameWinding + 2 * oppositePairs, action);
  if (this->Triangles.empty())
  {
    throw Refusal("every face is duplicated with the opposite winding: encloses no volume");
  }
}

void Validation::CheckManifoldness()
{
  const auto sharedUses = this->EdgeUses();
  const std::vector<EdgeUse>& uses = *sharedUses;
  vtkIdType boundary = 0, nonManifold = 0;
  // Corners (face, vertex) around a vertex joined across its manifold edges:
  // more than one fan at a vertex makes it non-manifold.
  const size_t corners = 3 * this->Triangles.size();
  UnionFind fans(corners);
  auto corner = [&](vtkIdType face, vtkIdType vertex)
  {
    const Triangle& t = this->Triangles[face];
    const int k = t[0] == vertex ? 0 : (t[1] == vertex ? 1 : 2);
    return static_cast<size_t>(3 * face + k);
  };
  ForEachEdge(uses,
    [&](size_t first, size_t last)
    {
      const size_t count = last - first;
      if (count == 1)
      {
        ++boundary;
      }
      else if (count > 2)
      {
        ++nonManifold;
      }
      else
      {
        const EdgeUse& x = uses[first];
        const EdgeUse& y = uses[first + 1];
        fans.Unite(corner(x.Face, x.A), corner(y.Face, x.A));
        fans.Unite(corner(x.Face, x.B), corner(y.Face, x.B));
      }
    });
  constexpr size_t none = std::numeric_limits<size_t>::max();
  std::vector<size_t> firstFan(this->Points.size(), none);
  std::vector<char> nonManifoldVertex(this->Points.size(), 0);
  for (size_t c = 0; c < corners; ++c)
  {
    const vtkIdType vertex = this->Triangles[c / 3][c % 3];
    const size_t root = fans.Find(c);
    size_t& first = firstFan[vertex];
    if (first == none)
    {
      first = root;
    }
    else if (first != root)
    {
      nonManifoldVertex[vertex] = 1;
    }
  }
  const auto vertices = std::count(nonManifoldVertex.begin(), nonManifoldVertex.end(), 1);
  if (boundary > 0)
  {
    this->AddDefect("boundary_edges", boundary, "see holes");
  }
  if (nonManifold > 0)
  {
    this->AddDefect("non_manifold_edges",
      nonManifold,
      "kept if their faces pair up into a closed surface (checked below)");
  }
  if (vertices > 0)
  {
    this->AddDefect(
      "non_manifold_vertices", vertices, "kept (surface pieces touching at a vertex)");
  }
}

void Validation::MakeOrientationConsistent()
{
  const auto sharedUses = this->EdgeUses();
  const std::vector<EdgeUse>& uses = *sharedUses;
  ParityUnionFind patches(this->Triangles.size());
  vtkIdType conflicts = 0;
  ForEachEdge(uses,
    [&](size_t first, size_t last)
    {
      if (last - first == 2)
      {
        // Consistent neighbours run their shared edge in opposite directions.
        const int relation = uses[first].Forward == uses[first + 1].Forward ? 1 : 0;
        if (!patches.Unite(uses[first].Face, uses[first + 1].Face, relation))
        {
          ++conflicts;
        }
      }
    });
  if (conflicts > 0)
  {
    if (!this->Options.WindingNumberFallback)
    {
      throw Refusal("non-orientable surface (Moebius-like): " + std::to_string(conflicts) +
                    " edges where no consistent orientation exists");
    }
    // Faces keep the orientation of a spanning tree of their patch; only the
    // conflicting edges disagree, and the winding number is wrong only near them.
    this->UseWindingNumber = true;
    this->AddDefect("non_orientable_edges",
      conflicts,
      std::to_string(conflicts) +
        " non-orientable edges (Moebius-like): inside/outside by winding number");
  }
  // Flip the minority of each patch: the fewest faces change.
  // Indexed by patch root: (faces of parity 0, of parity 1).
  std::vector<std::pair<size_t, size_t>> counts(this->Triangles.size(), { 0, 0 });
  std::vector<int> parity(this->Triangles.size());
  std::vector<size_t> root(this->Triangles.size());
  for (size_t f = 0; f < this->Triangles.size(); ++f)
  {
    auto [r, p] = patches.Find(f);
    root[f] = r;
    parity[f] = p;
    auto& c = counts[r];
    (p ? c.second : c.first) += 1;
  }
  vtkIdType flipped = 0;
  for (size_t f = 0; f < this->Triangles.size(); ++f)
  {
    const auto& c = counts[root[f]];
    const int flipParity = c.second > c.first ? 0 : 1;
    if (parity[f] == flipParity)
    {
      std::swap(this->Triangles[f][1], this->Triangles[f][2]);
      ++flipped;
    }
  }
  if (flipped > 0)
  {
    this->Report.Reoriented = true;
    this->AddDefect("inconsistent_orientation",
      flipped,
      "flipped " + std::to_string(flipped) + " faces to agree with their neighbours");
  }
}

std::vector<std::vector<vtkIdType>> Validation::Components()
{
  const auto sharedUses = this->EdgeUses();
  const std::vector<EdgeUse>& uses = *sharedUses;
  // The same triangles as last time (EdgeUses() compared them): the same
  // components (passes may renumber ComponentOfFace, so it is restored too).
  if (this->ComponentsGeneration == this->EdgeUsesGeneration)
  {
    this->ComponentOfFace = this->CachedComponentOfFace;
    return this->CachedComponents;
  }
  UnionFind pieces(this->Triangles.size());
  ForEachEdge(uses,
    [&](size_t first, size_t last)
    {
      for (size_t k = first + 1; k < last; ++k)
      {
        pieces.Unite(uses[first].Face, uses[k].Face);
      }
    });
  // Indexed by root: the component's number, in order of first face.
  constexpr size_t none = std::numeric_limits<size_t>::max();
  std::vector<size_t> index(this->Triangles.size(), none);
  std::vector<std::vector<vtkIdType>> components;
  this->ComponentOfFace.assign(this->Triangles.size(), 0);
  for (size_t f = 0; f < this->Triangles.size(); ++f)
  {
    size_t& number = index[pieces.Find(f)];
    if (number == none)
    {
      number = components.size();
      components.emplace_back();
    }
    components[number].push_back(static_cast<vtkIdType>(f));
    this->ComponentOfFace[f] = static_cast<vtkIdType>(number);
  }
  this->CachedComponents = components;
  this->CachedComponentOfFace = this->ComponentOfFace;
  this->ComponentsGeneration = this->EdgeUsesGeneration;
  return components;
}

void Validation::CloseHoles()
{
  const auto sharedUses = this->EdgeUses();
  const std::vector<EdgeUse>& uses = *sharedUses;
  // Boundary half-edges in the direction their face runs them.
  std::vector<std::pair<vtkIdType, vtkIdType>> boundary;
  std::vector<vtkIdType> boundaryFace;
  ForEachEdge(uses,
    [&](size_t first, size_t last)
    {
      if (last - first == 1)
      {
        const EdgeUse& e = uses[first];
        boundary.push_back(e.Forward ? std::make_pair(e.A, e.B) : std::make_pair(e.B, e.A));
        boundaryFace.push_back(e.Face);
      }
    });
  if (boundary.empty())
  {
    return;
  }
  const auto components = this->Components();
  std::vector<double> componentDiagonal(components.size()), componentArea(components.size(), 0.0);
  double totalArea = 0.0;
  for (size_t c = 0; c < components.size(); ++c)
  {
    Eigen::AlignedBox3d box;
    for (vtkIdType f : components[c])
    {
      for (vtkIdType id : this->Triangles[f])
      {
        box.extend(this->Points[id]);
      }
      componentArea[c] += Area(this->Points, this->Triangles[f]);
    }
    componentDiagonal[c] = box.diagonal().norm();
    totalArea += componentArea[c];
  }

  // Trace loops: from the end of each boundary half-edge continue with an
  // unused one starting there.
  std::unordered_multimap<vtkIdType, size_t> outgoing;
  for (size_t e = 0; e < boundary.size(); ++e)
  {
    outgoing.emplace(boundary[e].first, e);
  }
  std::vector<char> usedEdge(boundary.size(), 0);
  const bool sameComponentWalks =
    this->Options.WindingNumberFallback && this->Options.FillLargeHoles;
  struct Loop
  {
    std::vector<vtkIdType> Vertices;
    double Perimeter = 0.0;
    size_t Component = 0;
    bool Closed = true;
  };
  std::vector<Loop> loops;
  for (size_t start = 0; start < boundary.size(); ++start)
  {
    if (usedEdge[start])
    {
      continue;
    }
    Loop loop;
    loop.Component = this->ComponentOfFace[boundaryFace[start]];
    size_t e = start;
    while (true)
    {
      usedEdge[e] = 1;
      loop.Vertices.push_back(boundary[e].first);
      loop.Perimeter += (this->Points[boundary[e].second] - this->Points[boundary[e].first]).norm();
      if (boundary[e].second == boundary[start].first)
      {
        break;
      }
      size_t next = boundary.size();
      auto range = outgoing.equal_range(boundary[e].second);
      for (auto it = range.first; it != range.second; ++it)
      {
        if (!usedEdge[it->second])
        {
          next = it->second;
          break;
        }
      }
      // Where pieces touch at a vertex, the hole fills need each walk to stay
      // on its own piece (otherwise a piece removed as debris takes part of a
      // kept piece's walk with it).
      if (sameComponentWalks && next != boundary.size() &&
          this->ComponentOfFace[boundaryFace[next]] != static_cast<vtkIdType>(loop.Component))
      {
        for (auto it = range.first; it != range.second; ++it)
        {
          if (!usedEdge[it->second] && this->ComponentOfFace[boundaryFace[it->second]] ==
                                         static_cast<vtkIdType>(loop.Component))
          {
            next = it->second;
            break;
          }
        }
      }
      if (next == boundary.size())
      {
        loop.Closed = false; // the boundary runs into a non-manifold edge
        break;
      }
      e = next;
    }
    loops.push_back(std::move(loop));
  }

  // Decide per component: fill its holes, drop it as debris, or refuse.
  std::vector<char> componentOpen(components.size(), 0);
  double worstFraction = 0.0;
  size_t worstLoop = 0;
  for (size_t l = 0; l < loops.size(); ++l)
  {
    const Loop& loop = loops[l];
    const double fraction = loop.Perimeter / componentDiagonal[loop.Component];
    if (!loop.Closed || loop.Vertices.size() < 3 ||
        fraction > this->Options.MaxHolePerimeterFraction)
    {
      componentOpen[loop.Component] = 1;
      if (!loop.Closed || fraction > worstFraction)
      {
        worstFraction = loop.Closed ? fraction : 1e300;
        worstLoop = l;
      }
    }
  }
  vtkIdType debrisComponents = 0, debrisFaces = 0;
  std::vector<char> keepOpen(components.size(), 0); // open, kept for the winding number
  for (size_t c = 0; c < components.size(); ++c)
  {
    if (!componentOpen[c])
    {
      continue;
    }
    if (componentArea[c] > this->Options.MaxDebrisAreaFraction * totalArea)
    {
      const Loop& loop = loops[worstLoop];
      if (this->Options.WindingNumberFallback)
      {
        keepOpen[c] = 1;
        continue;
      }
      if (!loop.Closed)
      {
        throw Refusal("open surface: boundary edges that do not close into a loop "
                      "(they end at non-manifold edges)");
      }
      throw Refusal("open surface, cannot enclose a volume: hole of " +
                    std::to_string(loop.Vertices.size()) + " edges with perimeter " +
                    Format(loop.Perimeter) + " (" + Format(100.0 * worstFraction) +
                    "% of its component's size; at most " +
                    Format(100.0 * this->Options.MaxHolePerimeterFraction) + "% is filled)");
    }
    ++debrisComponents;
    debrisFaces += static_cast<vtkIdType>(components[c].size());
  }

  // A kept open component (winding-number path) has its holes closed where
  // that is safe: small ones with a fan, as in a closed component, larger ones
  // with a faired patch (FillLargeHoles). A component whose holes all close is
  // closed again and takes the exact path.
  std::vector<char> loopClosed(loops.size(), 0);
  vtkIdType filled = 0;
  double largestFilled = 0.0;
  for (size_t l = 0; l < loops.size(); ++l)
  {
    const Loop& loop = loops[l];
    const size_t c = loop.Component;
    const bool small =
      loop.Closed && loop.Vertices.size() >= 3 &&
      loop.Perimeter / componentDiagonal[c] <= this->Options.MaxHolePerimeterFraction;
    if (componentOpen[c] && !(keepOpen[c] && small && this->Options.FillLargeHoles))
    {
      continue;
    }
    loopClosed[l] = 1;
    ++filled;
    largestFilled = std::max(largestFilled, loop.Perimeter / componentDiagonal[c]);
    const auto& v = loop.Vertices;
    const size_t n = v.size();
    const size_t face = this->Triangles.size();
    // New faces run each boundary edge the other way round.
    if (n == 3)
    {
      this->Triangles.push_back({ v[2], v[1], v[0] });
    }
    else
    {
      Vec3 centroid = Vec3::Zero();
      for (vtkIdType id : v)
      {
        centroid += this->Points[id];
      }
      centroid /= static_cast<double>(n);
      const vtkIdType centre = static_cast<vtkIdType>(this->Points.size());
      this->Points.push_back(centroid);
      for (size_t i = 0; i < n; ++i)
      {
        this->Triangles.push_back({ centre, v[(i + 1) % n], v[i] });
      }
    }
    for (size_t f = face; f < this->Triangles.size(); ++f)
    {
      this->ComponentOfFace.push_back(static_cast<vtkIdType>(loop.Component));
    }
  }

  vtkIdType faired = 0, fairedFaces = 0, fairedPoints = 0;
  std::array<vtkIdType, 4> byContinuity{}; // unfaired, harmonic, biharmonic, triharmonic
  double largestFaired = 0.0, largestFairedArea = 0.0;
  std::map<std::string, vtkIdType> notFilled; // reason -> holes
  if (this->Options.FillLargeHoles && std::count(keepOpen.begin(), keepOpen.end(), 1) > 0)
  {
    vtkNew<vtkShapeSimHoleFiller> filler;
    filler->SetSurface(static_cast<vtkIdType>(this->Points.size()),
      this->Points.front().data(),
      static_cast<vtkIdType>(this->Triangles.size()),
      this->Triangles.front().data(),
      this->ComponentOfFace.data());
    std::vector<double> newPoints;
    std::vector<vtkIdType> newTriangles;
    for (size_t l = 0; l < loops.size(); ++l)
    {
      const Loop& loop = loops[l];
      const size_t c = loop.Component;
      if (!keepOpen[c] || loopClosed[l])
      {
        continue;
      }
      if (!loop.Closed)
      {
        ++notFilled["its boundary runs into non-manifold edges"];
        continue;
      }
      bool all = true;
      for (const auto& simple : SimpleLoops(loop.Vertices))
      {
        const size_t n = simple.size();
        if (n < 3)
        {
          ++notFilled["a slit (boundary of 2 edges)"];
          all = false;
          continue;
        }
        double perimeter = 0.0;
        for (size_t i = 0; i < n; ++i)
        {
          perimeter += (this->Points[simple[(i + 1) % n]] - this->Points[simple[i]]).norm();
        }
        double area = 0.0;
        if (filler->FillHole(simple,
              this->Options.MaxFilledAreaFraction * componentArea[c],
              newPoints,
              newTriangles,
              area))
        {
          ++faired;
          ++byContinuity[static_cast<size_t>(filler->GetLastContinuity() + 1)];
          fairedPoints += static_cast<vtkIdType>(newPoints.size() / 3);
          fairedFaces += static_cast<vtkIdType>(newTriangles.size() / 3);
          largestFaired = std::max(largestFaired, perimeter / componentDiagonal[c]);
          largestFairedArea = std::max(largestFairedArea, area / componentArea[c]);
        }
        else if (perimeter <= this->Options.MaxHolePerimeterFraction * componentDiagonal[c])
        {
          // A small part of a walk that touches itself, with no patch that
          // does not cut the surface: the small holes' fan, as elsewhere.
          Vec3 centroid = Vec3::Zero();
          for (vtkIdType id : simple)
          {
            centroid += this->Points[id];
          }
          centroid /= static_cast<double>(n);
          const vtkIdType centre = static_cast<vtkIdType>(this->Points.size());
          newPoints.assign({ centroid.x(), centroid.y(), centroid.z() });
          newTriangles.clear();
          for (size_t i = 0; i < n; ++i)
          {
            newTriangles.insert(newTriangles.end(), { centre, simple[(i + 1) % n], simple[i] });
          }
          filler->AddPatch(newPoints, newTriangles, static_cast<vtkIdType>(c));
          ++filled;
          largestFilled = std::max(largestFilled, perimeter / componentDiagonal[c]);
        }
        else
        {
          ++notFilled[filler->GetFailure()];
          all = false;
          continue;
        }
        for (size_t i = 0; i < newPoints.size(); i += 3)
        {
          this->Points.emplace_back(newPoints[i], newPoints[i + 1], newPoints[i + 2]);
        }
        for (size_t i = 0; i < newTriangles.size(); i += 3)
        {
          this->Triangles.push_back({ newTriangles[i], newTriangles[i + 1], newTriangles[i + 2] });
          this->ComponentOfFace.push_back(static_cast<vtkIdType>(c));
        }
      }
      loopClosed[l] = all ? 1 : 0;
    }
    // Components whose every hole is closed are closed again.
    std::vector<char> stillOpen(components.size(), 0);
    for (size_t l = 0; l < loops.size(); ++l)
    {
      stillOpen[loops[l].Component] |= loopClosed[l] ? 0 : 1;
    }
    for (size_t c = 0; c < components.size(); ++c)
    {
      if (keepOpen[c] && !stillOpen[c])
      {
        keepOpen[c] = 0;
        componentOpen[c] = 0;
      }
    }
  }
  if (filled > 0)
  {
    this->AddDefect("holes",
      filled,
      "filled " + std::to_string(filled) + " small holes with a fan around their centroid " +
        "(largest perimeter " + Format(100.0 * largestFilled) + "% of its component's size)");
  }
  if (faired > 0)
  {
    // The fairing each patch got (a lower one where the smoother patch would
    // have cut the surface).
    const char* names[] = { "unfaired", "harmonic", "biharmonic", "triharmonic" };
    std::string fairing;
    for (size_t k = byContinuity.size(); k-- > 0;)
    {
      if (byContinuity[k] > 0)
      {
        fairing += std::string(fairing.empty() ? "" : ", ") + std::to_string(byContinuity[k]) +
                   " " + names[k];
      }
    }
    this->AddDefect("faired_holes",
      faired,
      "filled " + std::to_string(faired) + " holes above " +
        Format(100.0 * this->Options.MaxHolePerimeterFraction) +
        "% of their component's size with a faired patch (Liepa 2003, CGAL: minimal-area "
        "triangulation refined to the rim's edge density, then faired: " +
        fairing + "): " + std::to_string(fairedFaces) + " faces, " + std::to_string(fairedPoints) +
        " new points (largest perimeter " + Format(100.0 * largestFaired) +
        "% of its component's size, largest patch " + Format(100.0 * largestFairedArea) +
        "% of its area)");
  }
  vtkIdType openLoops = 0, unclosedLoops = 0, openEdges = 0;
  double largestOpen = 0.0;
  for (size_t l = 0; l < loops.size(); ++l)
  {
    const Loop& loop = loops[l];
    if (keepOpen[loop.Component] && !loopClosed[l])
    {
      ++openLoops;
      unclosedLoops += loop.Closed ? 0 : 1;
      openEdges += static_cast<vtkIdType>(loop.Vertices.size());
      largestOpen = std::max(largestOpen, loop.Perimeter / componentDiagonal[loop.Component]);
    }
  }
  if (openLoops > 0)
  {
    this->UseWindingNumber = true;
    std::string action = std::to_string(openEdges) + " boundary edges in " +
                         std::to_string(openLoops) + " holes left open (largest perimeter " +
                         Format(100.0 * largestOpen) + "% of its component's size";
    if (unclosedLoops > 0)
    {
      action += "; " + std::to_string(unclosedLoops) + " run into non-manifold edges";
    }
    if (!notFilled.empty())
    {
      action += "; not filled:";
      for (const auto& [reason, count] : notFilled)
      {
        action += (action.back() == ':' ? " " : ", ") + std::to_string(count) + " x " + reason;
      }
    }
    this->AddDefect("open_holes", openLoops, action + "): inside/outside by winding number");
  }
  if (debrisComponents > 0)
  {
    std::vector<Triangle> kept;
    for (size_t f = 0; f < this->Triangles.size(); ++f)
    {
      if (!componentOpen[this->ComponentOfFace[f]] || keepOpen[this->ComponentOfFace[f]])
      {
        kept.push_back(this->Triangles[f]);
      }
    }
    this->Triangles.swap(kept);
    this->AddDefect("open_debris_components",
      debrisComponents,
      "removed " + std::to_string(debrisFaces) + " faces of open pieces carrying under " +
        Format(100.0 * this->Options.MaxDebrisAreaFraction) + "% of the area");
  }
}

void Validation::CheckClosed()
{
  // Every edge used as often in one direction as in the other: the surface is a
  // closed cycle, so its divergence-theorem volume does not depend on the origin.
  const auto sharedUses = this->EdgeUses();
  const std::vector<EdgeUse>& uses = *sharedUses;
  vtkIdType unpaired = 0, open = 0;
  ForEachEdge(uses,
    [&](size_t first, size_t last)
    {
      vtkIdType balance = 0;
      for (size_t k = first; k < last; ++k)
      {
        balance += uses[k].Forward ? 1 : -1;
      }
      if (balance != 0)
      {
        ++unpaired;
        open += (last - first == 1) ? 1 : 0;
      }
    });
  if (this->Options.WindingNumberFallback && unpaired > 0)
  {
    if (unpaired > open)
    {
      this->AddDefect("unpaired_non_manifold_edges",
        unpaired - open,
        std::to_string(unpaired - open) +
          " edges shared by 3 or more faces whose orientations do not pair up: inside/outside "
          "by winding number");
    }
    this->UseWindingNumber = true;
    return;
  }
  if (open > 0)
  {
    throw Refusal("open surface: " + std::to_string(open) + " boundary edges remain");
  }
  if (unpaired > 0)
  {
    throw Refusal("non-manifold edges: " + std::to_string(unpaired) +
                  " edges shared by 3 or more faces whose orientations do not pair up "
                  "(not a closed surface)");
  }
}

double BoxGap(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b)
{
  return (a.min() - b.max()).cwiseMax(b.min() - a.max()).cwiseMax(0.0).norm();
}

void Validation::RemoveFarDebris()
{
  const double fraction = this->Options.MaxDebrisVolumeFraction;
  if (!(fraction > 0.0))
  {
    return;
  }
  const auto components = this->Components();
  const size_t n = components.size();
  if (n < 2)
  {
    return;
  }
  // Every component is a closed cycle here, so its volume does not depend on
  // the origin; its sign is only fixed later, hence the magnitudes.
  std::vector<double> volume(n, 0.0);
  std::vector<Eigen::AlignedBox3d> boxes(n);
  for (size_t c = 0; c < n; ++c)
  {
    for (vtkIdType f : components[c])
    {
      volume[c] += SignedVolume(this->Points, this->Triangles[f], this->Centre);
      for (vtkIdType id : this->Triangles[f])
      {
        boxes[c].extend(this->Points[id]);
      }
    }
    volume[c] = std::abs(volume[c]);
  }
  const double total = std::accumulate(volume.begin(), volume.end(), 0.0);
  const size_t largest =
    static_cast<size_t>(std::max_element(volume.begin(), volume.end()) - volume.begin());
  // The body: the largest component and every one that is not small. Measured
  // against its box (not the largest component's), the small bones at the far
  // end of a foot or toes stay near the body.
  Eigen::AlignedBox3d body = boxes[largest];
  for (size_t c = 0; c < n; ++c)
  {
    if (volume[c] > fraction * total)
    {
      body.extend(boxes[c]);
    }
  }
  const double bodyDiagonal = body.diagonal().norm();
  std::vector<size_t> debris;
  std::vector<double> gap(n, 0.0);
  double debrisVolume = 0.0;
  for (size_t c = 0; c < n; ++c)
  {
    gap[c] = BoxGap(boxes[c], body);
    if (c != largest && volume[c] <= fraction * total &&
        gap[c] > this->Options.MinDebrisDistanceFraction * bodyDiagonal)
    {
      debris.push_back(c);
      debrisVolume += volume[c];
    }
  }
  // Many small far pieces that together are not small are part of the shape.
  if (debris.empty() || debrisVolume > fraction * total)
  {
    return;
  }
  std::stable_sort(
    debris.begin(), debris.end(), [&](size_t a, size_t b) { return volume[a] > volume[b]; });
  std::vector<char> drop(n, 0);
  vtkIdType faces = 0;
  std::string pieces;
  const size_t listed = 5;
  for (size_t k = 0; k < debris.size(); ++k)
  {
    const size_t c = debris[k];
    drop[c] = 1;
    faces += static_cast<vtkIdType>(components[c].size());
    vtkShapeSimSurfaceReport::RemovedComponent removed;
    removed.Faces = static_cast<vtkIdType>(components[c].size());
    removed.Volume = volume[c];
    removed.VolumeShare = volume[c] / total;
    removed.Distance = gap[c];
    removed.Closed = true;
    this->Report.Removed.push_back(removed);
    if (k < listed)
    {
      pieces += std::string(k == 0 ? "" : "; ") + std::to_string(components[c].size()) +
                " faces, volume " + Format(volume[c]) + " (" + Format(100.0 * volume[c] / total) +
                "%), " + Format(gap[c]) + " away (" + Format(gap[c] / bodyDiagonal) + " x)";
    }
  }
  if (debris.size() > listed)
  {
    pieces += "; " + std::to_string(debris.size() - listed) + " more";
  }
  std::vector<Triangle> kept;
  kept.reserve(this->Triangles.size() - static_cast<size_t>(faces));
  for (size_t f = 0; f < this->Triangles.size(); ++f)
  {
    if (!drop[this->ComponentOfFace[f]])
    {
      kept.push_back(this->Triangles[f]);
    }
  }
  this->Triangles.swap(kept);
  this->AddDefect("closed_debris_components",
    static_cast<vtkIdType>(debris.size()),
    "removed " + std::to_string(faces) + " faces of closed pieces carrying under " +
      Format(100.0 * fraction) + "% of the volume and farther than " +
      Format(this->Options.MinDebrisDistanceFraction) + " x the body's bounding-box diagonal (" +
      Format(bodyDiagonal) + ") from it: " + pieces);
}

void Validation::OrientComponents()
{
  auto components = this->Components();
  const size_t n = components.size();

  // Orientation units: a component or, when it is made of several patches
  // joined only along non-manifold edges and each closed on its own, those
  // patches (one of two solids touching along an edge may be the inverted one).
  const auto sharedUses = this->EdgeUses();
  const std::vector<EdgeUse>& uses = *sharedUses;
  UnionFind patches(this->Triangles.size());
  ForEachEdge(uses,
    [&](size_t first, size_t last)
    {
      if (last - first == 2)
      {
        patches.Unite(uses[first].Face, uses[first + 1].Face);
      }
    });
  std::vector<char> patchOpen(this->Triangles.size(), 0); // indexed by patch root
  ForEachEdge(uses,
    [&](size_t first, size_t last)
    {
      if (last - first <= 2)
      {
        return;
      }
      std::unordered_map<size_t, int> balance;
      for (size_t k = first; k < last; ++k)
      {
        balance[patches.Find(uses[k].Face)] += uses[k].Forward ? 1 : -1;
      }
      for (const auto& [root, b] : balance)
      {
        if (b != 0)
        {
          patchOpen[root] = 1;
        }
      }
    });
  std::vector<std::vector<vtkIdType>> units;
  std::vector<size_t> unitComponent;
  // A component's patches numbered in order of first face, by patch root (an
  // array reset after each component: a hash map per component was a tenth
  // of the validation).
  constexpr size_t unnumbered = std::numeric_limits<size_t>::max();
  std::vector<size_t> index(this->Triangles.size(), unnumbered);
  std::vector<size_t> roots;
  for (size_t c = 0; c < n; ++c)
  {
    bool allClosed = true;
    roots.clear();
    for (vtkIdType f : components[c])
    {
      const size_t root = patches.Find(f);
      allClosed = allClosed && !patchOpen[root];
      if (index[root] == unnumbered)
      {
        index[root] = roots.size();
        roots.push_back(root);
      }
    }
    if (roots.size() > 1 && allClosed)
    {
      const size_t base = units.size();
      units.resize(base + roots.size());
      unitComponent.resize(units.size(), c);
      for (vtkIdType f : components[c])
      {
        units[base + index[patches.Find(f)]].push_back(f);
      }
    }
    else
    {
      units.push_back(components[c]);
      unitComponent.push_back(c);
    }
    for (const size_t root : roots)
    {
      index[root] = unnumbered;
    }
  }

  const size_t m = units.size();
  std::vector<double> unitVolume(m, 0.0);
  std::vector<Eigen::AlignedBox3d> boxes(m);
  for (size_t u = 0; u < m; ++u)
  {
    for (vtkIdType f : units[u])
    {
      unitVolume[u] += SignedVolume(this->Points, this->Triangles[f], this->Centre);
      for (vtkIdType id : this->Triangles[f])
      {
        boxes[u].extend(this->Points[id]);
      }
    }
  }
  // Inside out: a negative volume, or, on the winding-number path (where an
  // open piece's volume depends on the origin), a negative jump of its own
  // winding number across its faces (about +1 from back to front when the
  // faces point outwards).
  std::vector<char> inverted(m, 0);
  for (size_t u = 0; u < m; ++u)
  {
    inverted[u] = unitVolume[u] < 0.0;
    if (this->UseWindingNumber)
    {
      inverted[u] = this->WindingJump(units[u]) < 0.0;
    }
  }
  std::vector<char> unitCavity(m, 0);
  vtkIdType reversed = 0, cavities = 0;
  for (size_t u = 0; u < m; ++u)
  {
    if (!inverted[u])
    {
      continue;
    }
    const Vec3 probe = this->Points[this->Triangles[units[u].front()][0]];
    bool nested = false;
    for (size_t other = 0; other < m && !nested; ++other)
    {
      if (other != u && boxes[other].contains(boxes[u]) &&
          std::abs(WindingNumber(this->Points, this->Triangles, units[other], probe)) > 0.5)
      {
        nested = true;
      }
    }
    if (nested)
    {
      unitCavity[u] = 1;
      ++cavities;
      continue;
    }
    for (vtkIdType f : units[u])
    {
      std::swap(this->Triangles[f][1], this->Triangles[f][2]);
    }
    unitVolume[u] = -unitVolume[u];
    ++reversed;
  }
  // Only for input that was not closed as read: a watertight input is
  // certified closed and keeps the exact path (its pieces' volumes add up).
  if (this->Options.WindingNumberFallback && !this->Report.Watertight)
  {
    this->FindOverlaps(units, unitVolume, unitCavity, boxes);
  }
  if (reversed > 0)
  {
    this->Report.Reoriented = true;
    this->AddDefect("inverted_components",
      reversed,
      "reversed " + std::to_string(reversed) + " closed pieces with negative volume (inside out)");
  }
  if (cavities > 0)
  {
    this->AddDefect("cavities", cavities, "kept inward-facing (nested inside another piece)");
  }
  std::vector<double> volume(n, 0.0);
  std::vector<char> cavity(n, 1);
  for (size_t u = 0; u < m; ++u)
  {
    volume[unitComponent[u]] += unitVolume[u];
    cavity[unitComponent[u]] = cavity[unitComponent[u]] && unitCavity[u];
  }
  double total = std::accumulate(volume.begin(), volume.end(), 0.0);
  if (!(total > 0.0) && !this->UseWindingNumber)
  {
    throw Refusal("the surface encloses no volume (total signed volume " + Format(total) + ")");
  }
  // Largest first, so reports read naturally.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(),
    order.end(),
    [&](size_t a, size_t b) { return std::abs(volume[a]) > std::abs(volume[b]); });
  std::vector<vtkIdType> rank(n);
  this->Report.Components.clear();
  double area = 0.0;
  for (size_t r = 0; r < n; ++r)
  {
    const size_t c = order[r];
    rank[c] = static_cast<vtkIdType>(r);
    vtkShapeSimSurfaceReport::Component component;
    component.Faces = static_cast<vtkIdType>(components[c].size());
    component.Volume = volume[c];
    component.VolumeShare = volume[c] / total;
    component.Cavity = cavity[c];
    for (vtkIdType f : components[c])
    {
      component.Area += Area(this->Points, this->Triangles[f]);
    }
    area += component.Area;
    this->Report.Components.push_back(component);
  }
  for (auto& c : this->ComponentOfFace)
  {
    c = rank[c];
  }
  this->Report.Volume = total;
  this->Report.Area = area;
}

double Validation::WindingJump(const std::vector<vtkIdType>& faces)
{
  std::vector<Triangle> triangles;
  for (vtkIdType f : faces)
  {
    triangles.push_back(this->Triangles[f]);
  }
  // At most 128 evaluations: for small pieces the exact sum is cheaper than
  // building the tree (which bisects slivers).
  vtkNew<vtkShapeSimWindingNumber> winding;
  const bool exact = faces.size() <= ExactWindingFaces;
  if (!exact)
  {
    winding->SetTriangles(static_cast<int64_t>(this->Points.size()),
      this->Points.front().data(),
      static_cast<int64_t>(triangles.size()),
      reinterpret_cast<const int64_t*>(triangles.front().data()));
  }
  auto evaluate = [&](const Vec3& q)
  {
    return exact ? WindingNumber(this->Points, this->Triangles, faces, q)
                 : winding->Evaluate(q.data());
  };
  // 1e-3 of each face's size behind and in front of up to 64 faces.
  double jump = 0.0;
  const size_t step = std::max<size_t>(1, triangles.size() / 64);
  for (size_t k = 0; k < triangles.size(); k += step)
  {
    const Vec3& a = this->Points[triangles[k][0]];
    const Vec3& b = this->Points[triangles[k][1]];
    const Vec3& c = this->Points[triangles[k][2]];
    const Vec3 n = (b - a).cross(c - a);
    const double length = n.norm();
    if (!(length > 0.0))
    {
      continue;
    }
    const Vec3 centre = (a + b + c) / 3.0;
    const Vec3 offset = 1e-3 * std::sqrt(0.5 * length) * n / length;
    const Vec3 back = centre - offset, front = centre + offset;
    jump += evaluate(back) - evaluate(front);
  }
  return jump;
}

void Validation::FindOverlaps(const std::vector<std::vector<vtkIdType>>& units,
  const std::vector<double>& unitVolume,
  const std::vector<char>& unitCavity,
  const std::vector<Eigen::AlignedBox3d>& boxes)
{
  // Outward pieces inside (or through) another outward piece: the sum of
  // their volumes counts the overlap twice; {w > 1/2} is their union.
  const size_t m = units.size();
  std::vector<vtkSmartPointer<vtkShapeSimWindingNumber>> trees(m);
  vtkIdType overlapping = 0;
  for (size_t u = 0; u < m; ++u)
  {
    if (unitCavity[u] || !(unitVolume[u] > 0.0))
    {
      continue;
    }
    // Overlapping: at least a quarter of 32 corners spread over the piece lie
    // inside one other piece (copies, nested or interpenetrating shells).
    bool overlaps = false;
    const size_t step = std::max<size_t>(1, units[u].size() / 32);
    for (size_t o = 0; o < m && !overlaps; ++o)
    {
      if (o == u || unitCavity[o] || !(unitVolume[o] > 0.0) || !boxes[o].intersects(boxes[u]))
      {
        continue;
      }
      // Up to 32 probes: small pieces are summed exactly (see WindingJump).
      const bool exact = units[o].size() <= ExactWindingFaces;
      if (!exact && !trees[o])
      {
        std::vector<Triangle> faces;
        for (vtkIdType f : units[o])
        {
          faces.push_back(this->Triangles[f]);
        }
        trees[o] = vtkSmartPointer<vtkShapeSimWindingNumber>::New();
        trees[o]->SetTriangles(static_cast<int64_t>(this->Points.size()),
          this->Points.front().data(),
          static_cast<int64_t>(faces.size()),
          reinterpret_cast<const int64_t*>(faces.front().data()));
      }
      size_t probes = 0, inside = 0;
      for (size_t k = 0; k < units[u].size(); k += step)
      {
        const Vec3& probe = this->Points[this->Triangles[units[u][k]][0]];
        ++probes;
        inside += boxes[o].contains(probe) &&
                      (exact ? WindingNumber(this->Points, this->Triangles, units[o], probe)
                             : trees[o]->Evaluate(probe.data())) > 0.5
                    ? 1
                    : 0;
      }
      overlaps = 4 * inside >= probes;
    }
    overlapping += overlaps ? 1 : 0;
  }
  if (overlapping > 0)
  {
    this->UseWindingNumber = true;
    this->AddDefect("overlapping_shells",
      overlapping,
      std::to_string(overlapping) +
        " outward closed pieces overlap or lie inside another: inside/outside by winding "
        "number (their union; the volume is not the sum of the pieces')");
  }
}

void Validation::VolumeByWindingNumber()
{
  // Every face as oriented above; the volume is that of {w > 1/2}.
  vtkNew<vtkShapeSimWindingNumber> winding;
  winding->SetSliverLength(1.0 / this->Options.OccupancyResolution); // the grid's scale
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "points must be packed");
  static_assert(sizeof(vtkIdType) == sizeof(int64_t), "ids must be 64-bit");
  winding->SetTriangles(static_cast<int64_t>(this->Points.size()),
    this->Points.front().data(),
    static_cast<int64_t>(this->Triangles.size()),
    reinterpret_cast<const int64_t*>(this->Triangles.front().data()));
  // A margin above the tree's error: a flat sheet's w approaches 1/2 from below.
  // Stops early once a probe is clearly inside (solids do at once).
  const double maximum = winding->MaximumNearSurface(4096, 0.75);
  if (!(maximum > 0.51))
  {
    throw Refusal("open surface that encloses nothing: its winding number never exceeds 1/2 "
                  "(largest near the surface " +
                  Format(maximum) + "; a sheet, not a solid)");
  }
  double volume, centroid[3], inertia[9];
  if (!winding->ComputeOccupancyMoments(
        this->Options.OccupancyResolution, volume, centroid, inertia))
  {
    throw Refusal("open surface that encloses nothing: no point of its bounding box has a "
                  "winding number above 1/2");
  }
  this->Report.Volume = volume;
  this->Report.InsideOutsideByWindingNumber = true;
  std::copy(centroid, centroid + 3, this->OccupancyCentroid);
  std::copy(inertia, inertia + 9, this->OccupancyInertia);
  for (auto& c : this->Report.Components)
  {
    c.VolumeShare = c.Volume / volume;
  }
}

void Validation::RemoveUnusedPoints()
{
  std::vector<vtkIdType> map(this->Points.size(), -1);
  std::vector<Vec3> kept;
  for (auto& t : this->Triangles)
  {
    for (auto& id : t)
    {
      if (map[id] < 0)
      {
        map[id] = static_cast<vtkIdType>(kept.size());
        kept.push_back(this->Points[id]);
      }
      id = map[id];
    }
  }
  this->Points.swap(kept);
}

void Validation::Run(vtkPolyData* input)
{
  this->Load(input);
  this->Report.Watertight = IsWatertight(this->Triangles, *this->EdgeUses());
  this->MergePoints();
  this->RemoveDegenerateFaces();
  if (this->Triangles.empty())
  {
    throw Refusal("every face is degenerate: cannot enclose a volume");
  }
  this->RemoveDuplicateFaces();
  this->CheckManifoldness();
  this->MakeOrientationConsistent();
  this->CloseHoles();
  if (this->Triangles.empty())
  {
    throw Refusal("only open debris: cannot enclose a volume");
  }
  this->CheckClosed();
  if (!this->UseWindingNumber)
  {
    // Component volumes of an open surface depend on the origin: no debris rule.
    this->RemoveFarDebris();
  }
  this->OrientComponents();
  this->RemoveUnusedPoints();
  if (this->UseWindingNumber)
  {
    this->VolumeByWindingNumber();
  }
  this->Report.Points = static_cast<vtkIdType>(this->Points.size());
  this->Report.Faces = static_cast<vtkIdType>(this->Triangles.size());
}

void AddReportToFieldData(const vtkShapeSimSurfaceReport& report, vtkFieldData* fields)
{
  auto addInt = [&](const char* name, int value)
  {
    vtkNew<vtkIntArray> a;
    a->SetName(name);
    a->InsertNextValue(value);
    fields->AddArray(a);
  };
  auto addDouble = [&](const char* name, double value)
  {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->InsertNextValue(value);
    fields->AddArray(a);
  };
  addInt("Watertight", report.Watertight);
  addInt("Reoriented", report.Reoriented);
  addDouble("Volume", report.Volume);
  addDouble("Area", report.Area);
  addInt("InsideOutsideByWindingNumber", report.InsideOutsideByWindingNumber);
  vtkNew<vtkIdTypeArray> faces;
  faces->SetName("ComponentFaces");
  vtkNew<vtkDoubleArray> volumes, shares;
  volumes->SetName("ComponentVolume");
  shares->SetName("ComponentVolumeShare");
  for (const auto& c : report.Components)
  {
    faces->InsertNextValue(c.Faces);
    volumes->InsertNextValue(c.Volume);
    shares->InsertNextValue(c.VolumeShare);
  }
  fields->AddArray(faces);
  fields->AddArray(volumes);
  fields->AddArray(shares);
  vtkNew<vtkStringArray> kinds, actions;
  kinds->SetName("DefectKind");
  actions->SetName("DefectAction");
  vtkNew<vtkIdTypeArray> counts;
  counts->SetName("DefectCount");
  for (const auto& d : report.Defects)
  {
    kinds->InsertNextValue(d.Kind);
    counts->InsertNextValue(d.Count);
    actions->InsertNextValue(d.Action);
  }
  fields->AddArray(kinds);
  fields->AddArray(counts);
  fields->AddArray(actions);
}
}

int vtkShapeSimSurfaceValidator::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0]);
  vtkPolyData* output = vtkPolyData::GetData(outputVector);
  this->Report = vtkShapeSimSurfaceReport();
  this->SetErrorCode(vtkErrorCode::NoError);
  output->Initialize();
  if (!input)
  {
    vtkErrorMacro("no input surface");
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }

  Validation validation({ this->MergeTolerance,
                          this->MaxHolePerimeterFraction,
                          this->MaxDebrisAreaFraction,
                          this->MaxDebrisVolumeFraction,
                          this->MinDebrisDistanceFraction,
                          this->WindingNumberFallback,
                          this->OccupancyResolution,
                          this->FillLargeHoles,
                          this->MaxFilledAreaFraction },
    this->Report);
  try
  {
    validation.Run(input);
  }
  catch (const Refusal& refusal)
  {
    vtkErrorMacro(<< refusal.what());
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    return 0;
  }

  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(validation.Points.size()));
  for (size_t i = 0; i < validation.Points.size(); ++i)
  {
    points->SetPoint(static_cast<vtkIdType>(i), validation.Points[i].data());
  }
  // Offsets and connectivity filled in place (not cell by cell).
  const vtkIdType faces = static_cast<vtkIdType>(validation.Triangles.size());
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfValues(faces + 1);
  connectivity->SetNumberOfValues(3 * faces);
  for (vtkIdType f = 0; f <= faces; ++f)
  {
    offsets->SetValue(f, 3 * f);
  }
  static_assert(sizeof(Triangle) == 3 * sizeof(vtkIdType), "triangles must be packed");
  std::copy_n(validation.Triangles.front().data(), 3 * faces, connectivity->GetPointer(0));
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);
  output->SetPoints(points);
  output->SetPolys(polys);
  vtkNew<vtkIdTypeArray> component;
  component->SetName("ComponentId");
  component->SetNumberOfValues(static_cast<vtkIdType>(validation.ComponentOfFace.size()));
  for (size_t f = 0; f < validation.ComponentOfFace.size(); ++f)
  {
    component->SetValue(static_cast<vtkIdType>(f), validation.ComponentOfFace[f]);
  }
  output->GetCellData()->AddArray(component);
  AddReportToFieldData(this->Report, output->GetFieldData());
  if (this->Report.InsideOutsideByWindingNumber)
  {
    vtkShapeSimWindingNumber::StoreOccupancyMoments(output,
      this->OccupancyResolution,
      this->Report.Volume,
      validation.OccupancyCentroid,
      validation.OccupancyInertia);
  }
  return 1;
}

void vtkShapeSimSurfaceValidator::CopySettings(vtkShapeSimSurfaceValidator* other)
{
  if (!other || other == this)
  {
    return;
  }
  this->SetMergeTolerance(other->GetMergeTolerance());
  this->SetMaxHolePerimeterFraction(other->GetMaxHolePerimeterFraction());
  this->SetMaxDebrisAreaFraction(other->GetMaxDebrisAreaFraction());
  this->SetMaxDebrisVolumeFraction(other->GetMaxDebrisVolumeFraction());
  this->SetMinDebrisDistanceFraction(other->GetMinDebrisDistanceFraction());
  this->SetWindingNumberFallback(other->GetWindingNumberFallback());
  this->SetOccupancyResolution(other->GetOccupancyResolution());
  this->SetFillLargeHoles(other->GetFillLargeHoles());
  this->SetMaxFilledAreaFraction(other->GetMaxFilledAreaFraction());
}

void vtkShapeSimSurfaceValidator::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "MergeTolerance: " << this->MergeTolerance << "\n";
  os << indent << "MaxHolePerimeterFraction: " << this->MaxHolePerimeterFraction << "\n";
  os << indent << "MaxDebrisAreaFraction: " << this->MaxDebrisAreaFraction << "\n";
  os << indent << "MaxDebrisVolumeFraction: " << this->MaxDebrisVolumeFraction << "\n";
  os << indent << "MinDebrisDistanceFraction: " << this->MinDebrisDistanceFraction << "\n";
  os << indent << "WindingNumberFallback: " << this->WindingNumberFallback << "\n";
  os << indent << "OccupancyResolution: " << this->OccupancyResolution << "\n";
  os << indent << "FillLargeHoles: " << this->FillLargeHoles << "\n";
  os << indent << "MaxFilledAreaFraction: " << this->MaxFilledAreaFraction << "\n";
  os << indent << "Watertight: " << this->Report.Watertight << "\n";
  os << indent << "Volume: " << this->Report.Volume << "\n";
}
