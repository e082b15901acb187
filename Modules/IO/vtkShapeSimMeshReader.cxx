#include "vtkShapeSimMeshReader.h"
#include "vtkShapeSimMeshParsing.h"
#include "vtkShapeSimTriangles.h"

#include "vtkShapeSimErrorCode.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkDoubleArray.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTriangleFilter.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <unordered_map>
#include <vector>

vtkStandardNewMacro(vtkShapeSimMeshReader);

namespace
{
using vtkShapeSimMeshParsing::CountText;
using vtkShapeSimMeshParsing::IsSpace;
using vtkShapeSimMeshParsing::LineRef;
using vtkShapeSimMeshParsing::ParseDouble;
using vtkShapeSimMeshParsing::ParseInt;
using vtkShapeSimMeshParsing::Quote;
using vtkShapeSimMeshParsing::ReadError;
using vtkShapeSimMeshParsing::TokenCursor;
using vtkShapeSimMeshParsing::Tokens;

std::string Lower(std::string text)
{
  std::transform(text.begin(),
    text.end(),
    text.begin(),
    [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

std::string Extension(const std::string& path)
{
  return Lower(std::filesystem::path(path).extension().string());
}

std::string ReadWholeFile(const std::string& path, std::uintmax_t size)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw ReadError(vtkErrorCode::CannotOpenFileError, "cannot open file for reading");
  }
  std::string data(static_cast<size_t>(size), '\0');
  in.read(data.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size)
  {
    throw ReadError(vtkErrorCode::CannotOpenFileError, "could not read the whole file");
  }
  return data;
}

template<typename Function>
void ForEachLine(std::string_view data, Function&& function)
{
  size_t start = 0;
  size_t number = 1;
  while (start < data.size())
  {
    size_t end = data.find('\n', start);
    if (end == std::string_view::npos)
    {
      end = data.size();
    }
    function(data.substr(start, end - start), number++);
    start = end + 1;
  }
}

// tokens[1..3] of line `number` as finite coordinates, or a ReadError.
void ParseCoordinates(const std::vector<std::string_view>& tokens, size_t number, double x[3])
{
  for (int k = 0; k < 3; ++k)
  {
    if (!ParseDouble(tokens[k + 1], x[k]))
    {
      throw ReadError(
        LineRef(number) + "non-numeric coordinate '" + std::string(tokens[k + 1]) + "'");
    }
    if (!std::isfinite(x[k]))
    {
      throw ReadError(LineRef(number) + "non-finite coordinate (NaN or inf)");
    }
  }
}

// Merges corners with bit-identical coordinates: STL stores each triangle's
// corners separately, and only exact equality is an unambiguous merge here.
class ExactPointMerger
{
public:
  explicit ExactPointMerger(vtkPoints* points)
    : Points(points)
  {
  }
  vtkIdType Insert(double x, double y, double z)
  {
    // +0.0 turns -0 into +0 so both spellings of zero merge.
    const std::array<double, 3> key{ x + 0.0, y + 0.0, z + 0.0 };
    auto found = this->Ids.find(key);
    if (found != this->Ids.end())
    {
      return found->second;
    }
    const vtkIdType id = this->Points->InsertNextPoint(key.data());
    this->Ids.emplace(key, id);
    return id;
  }

private:
  struct Hash
  {
    size_t operator()(const std::array<double, 3>& p) const
    {
      size_t h = 1469598103934665603ull;
      for (double v : p)
      {
        std::uint64_t bits;
        std::memcpy(&bits, &v, sizeof bits);
        h = (h ^ bits) * 1099511628211ull;
        h ^= h >> 29;
      }
      return h;
    }
  };
  vtkPoints* Points;
  std::unordered_map<std::array<double, 3>, vtkIdType, Hash> Ids;
};

vtkSmartPointer<vtkPolyData> NewPolyData(vtkPoints* points, vtkCellArray* polys)
{
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  mesh->SetPoints(points);
  mesh->SetPolys(polys);
  return mesh;
}

// ---------------------------------------------------------------- STL
bool LooksLikeAsciiStl(const std::string& data)
{
  size_t i = 0;
  while (i < data.size() && std::isspace(static_cast<unsigned char>(data[i])))
  {
    ++i;
  }
  if (Lower(data.substr(i, 5)) != "solid")
  {
    return false;
  }
  // Binary files may start with "solid" too; their triangle records hold
  // NUL bytes and control characters an ascii file never has.
  const size_t probe = std::min<size_t>(data.size(), 4096);
  for (size_t k = 0; k < probe; ++k)
  {
    const unsigned char c = static_cast<unsigned char>(data[k]);
    if (c < 9 || (c > 13 && c < 32) || c == 127)
    {
      return false;
    }
  }
  return true;
}

vtkSmartPointer<vtkPolyData> ReadBinaryStl(const std::string& data)
{
  if (data.size() < 84)
  {
    throw ReadError(vtkErrorCode::PrematureEndOfFileError,
      "truncated binary STL: " + std::to_string(data.size()) +
        " bytes, shorter than the 84-byte header");
  }
  std::uint32_t count = 0;
  std::memcpy(&count, data.data() + 80, 4);
  // Check the declared count against the file size before allocating.
  const std::uint64_t needed = 84 + 50 * static_cast<std::uint64_t>(count);
  if (needed > data.size())
  {
    throw ReadError(vtkErrorCode::PrematureEndOfFileError,
      "truncated binary STL: header claims " + std::to_string(count) + " triangles (" +
        std::to_string(needed) + " bytes) but the file has " + std::to_string(data.size()) +
        " bytes");
  }
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> polys;
  polys->AllocateEstimate(count, 3);
  ExactPointMerger merger(points);
  for (std::uint32_t t = 0; t < count; ++t)
  {
    const char* record = data.data() + 84 + 50 * static_cast<size_t>(t);
    float corner[9];
    std::memcpy(corner, record + 12, sizeof corner); // little-endian, as the format
    vtkIdType ids[3];
    for (int k = 0; k < 3; ++k)
    {
      const double x = corner[3 * k], y = corner[3 * k + 1], z = corner[3 * k + 2];
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      {
        throw ReadError("non-finite coordinate (NaN or inf) in triangle " + std::to_string(t));
      }
      ids[k] = merger.Insert(x, y, z);
    }
    polys->InsertNextCell(3, ids);
  }
  return NewPolyData(points, polys);
}

vtkSmartPointer<vtkPolyData> ReadAsciiStl(const std::string& data)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> polys;
  ExactPointMerger merger(points);
  std::vector<vtkIdType> loop;
  bool inFacet = false;
  size_t lastLine = 0;
  ForEachLine(data,
    [&](std::string_view line, size_t number)
    {
      lastLine = number;
      const auto tokens = Tokens(line);
      if (tokens.empty())
      {
        return;
      }
      const std::string keyword = Lower(std::string(tokens[0]));
      if (keyword == "solid" || keyword == "endsolid" || keyword == "outer" || keyword == "endloop")
      {
        return;
      }
      if (keyword == "facet")
      {
        if (inFacet)
        {
          throw ReadError(LineRef(number) + "'facet' inside a facet");
        }
        inFacet = true;
        loop.clear();
      }
      else if (keyword == "vertex")
      {
        double x[3];
        if (!inFacet)
        {
          throw ReadError(LineRef(number) + "'vertex' outside a facet");
        }
        if (tokens.size() != 4)
        {
          throw ReadError(LineRef(number) + "a vertex needs 3 coordinates");
        }
        ParseCoordinates(tokens, number, x);
        loop.push_back(merger.Insert(x[0], x[1], x[2]));
      }
      else if (keyword == "endfacet")
      {
        if (!inFacet || loop.size() < 3)
        {
          throw ReadError(LineRef(number) + "facet with fewer than 3 vertices");
        }
        polys->InsertNextCell(static_cast<vtkIdType>(loop.size()), loop.data());
        inFacet = false;
      }
      else
      {
        throw ReadError(
          LineRef(number) + "unexpected '" + std::string(tokens[0]) + "' in ascii STL");
      }
    });
  if (inFacet)
  {
    throw ReadError(vtkErrorCode::PrematureEndOfFileError,
      LineRef(lastLine) + "file ends inside a facet (truncated ascii STL)");
  }
  return NewPolyData(points, polys);
}

vtkSmartPointer<vtkPolyData> ReadStl(const std::string& data, std::string& format)
{
  if (data.size() >= 84)
  {
    std::uint32_t count = 0;
    std::memcpy(&count, data.data() + 80, 4);
    // An exact size match is binary whatever the header text says.
    if (84 + 50 * static_cast<std::uint64_t>(count) == data.size())
    {
      format = "stl-binary";
      return ReadBinaryStl(data);
    }
  }
  if (LooksLikeAsciiStl(data))
  {
    format = "stl-ascii";
    return ReadAsciiStl(data);
  }
  format = "stl-binary";
  return ReadBinaryStl(data);
}

// ---------------------------------------------------------------- OBJ
vtkSmartPointer<vtkPolyData> ReadObj(const std::string& data, vtkIdType& lineCount)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> polys;
  std::vector<vtkIdType> face;
  long long maxIndex = -1;
  size_t maxIndexLine = 0;
  ForEachLine(data,
    [&](std::string_view line, size_t number)
    {
      const auto tokens = Tokens(line);
      if (tokens.empty())
      {
        return;
      }
      if (tokens[0] == "v")
      {
        if (tokens.size() < 4)
        {
          throw ReadError(LineRef(number) + "a vertex needs 3 coordinates");
        }
        double x[3];
        ParseCoordinates(tokens, number, x);
        points->InsertNextPoint(x);
      }
      else if (tokens[0] == "f")
      {
        face.clear();
        const long long defined = points->GetNumberOfPoints();
        for (size_t k = 1; k < tokens.size(); ++k)
        {
          const std::string_view position = tokens[k].substr(0, tokens[k].find('/'));
          long long index = 0;
          if (!ParseInt(position, index))
          {
            throw ReadError(
              LineRef(number) + "non-numeric face index '" + std::string(tokens[k]) + "'");
          }
          if (index == 0)
          {
            throw ReadError(LineRef(number) + "face index 0 (OBJ indices start at 1)");
          }
          // Negative indices count back from the last vertex defined so far.
          const long long zeroBased = index < 0 ? defined + index : index - 1;
          if (zeroBased < 0)
          {
            throw ReadError(LineRef(number) + "relative face index " + std::to_string(index) +
                            " points before the first vertex (" + std::to_string(defined) +
                            " defined)");
          }
          if (zeroBased > maxIndex)
          {
            maxIndex = zeroBased;
            maxIndexLine = number;
          }
          face.push_back(static_cast<vtkIdType>(zeroBased));
        }
        if (face.size() < 3)
        {
          throw ReadError(LineRef(number) + "face with fewer than 3 vertices");
        }
        polys->InsertNextCell(static_cast<vtkIdType>(face.size()), face.data());
      }
      else if (tokens[0] == "l" || tokens[0] == "p")
      {
        ++lineCount;
      }
      // Other records (vt, vn, o, g, s, usemtl, mtllib, comments) carry no geometry.
    });
  if (maxIndex >= points->GetNumberOfPoints())
  {
    throw ReadError(LineRef(maxIndexLine) + "face index " + std::to_string(maxIndex + 1) +
                    " out of range (" + std::to_string(points->GetNumberOfPoints()) + " vertices)");
  }
  return NewPolyData(points, polys);
}

// ---------------------------------------------------------------- text
// Text dialects users produce: a UTF-8 byte-order mark is dropped; UTF-16
// (with a byte-order mark) is narrowed when it holds only ASCII, which is all
// any of these formats uses, and refused otherwise; UTF-16 without a mark (NUL
// bytes between the characters of a text format) is refused with the reason.
void DecodeText(std::string& data, bool textFormat)
{
  if (data.size() >= 3 && static_cast<unsigned char>(data[0]) == 0xEF &&
      static_cast<unsigned char>(data[1]) == 0xBB && static_cast<unsigned char>(data[2]) == 0xBF)
  {
    data.erase(0, 3);
    return;
  }
  if (data.size() >= 2)
  {
    const unsigned char b0 = static_cast<unsigned char>(data[0]);
    const unsigned char b1 = static_cast<unsigned char>(data[1]);
    if ((b0 == 0xFF && b1 == 0xFE) || (b0 == 0xFE && b1 == 0xFF))
    {
      const bool little = b0 == 0xFF;
      if (data.size() % 2 != 0)
      {
        throw ReadError(vtkErrorCode::PrematureEndOfFileError,
          "UTF-16 text with an odd number of bytes (truncated)");
      }
      std::string narrow;
      narrow.reserve(data.size() / 2);
      for (size_t i = 2; i + 1 < data.size(); i += 2)
      {
        const unsigned unit =
          little
            ? static_cast<unsigned char>(data[i]) | (static_cast<unsigned char>(data[i + 1]) << 8)
            : (static_cast<unsigned char>(data[i]) << 8) | static_cast<unsigned char>(data[i + 1]);
        if (unit == 0 || unit >= 0x80)
        {
          throw ReadError("UTF-16 text with non-ASCII characters; save the file as UTF-8 or ASCII");
        }
        narrow.push_back(static_cast<char>(unit));
      }
      data.swap(narrow);
      return;
    }
  }
  if (textFormat)
  {
    // The first line only: a binary OFF body holds NUL bytes, its header
    // line ("OFF BINARY") none.
    const size_t probe = std::min<size_t>({ data.size(), 256, data.find('\n') });
    size_t zeros = 0;
    for (size_t i = 0; i < probe; ++i)
    {
      zeros += data[i] == '\0';
    }
    if (probe >= 4 && zeros * 3 >= probe)
    {
      throw ReadError(
        "looks like UTF-16 text without a byte-order mark; save the file as UTF-8 or ASCII");
    }
  }
}

// ---------------------------------------------------------------- parsed
vtkSmartPointer<vtkPolyData> ToPolyData(vtkShapeSimMeshParsing::ParsedMesh&& parsed)
{
  CheckFaces(parsed);
  vtkNew<vtkDoubleArray> coordinates;
  coordinates->SetNumberOfComponents(3);
  coordinates->SetNumberOfTuples(parsed.GetNumberOfPoints());
  std::copy(parsed.Points.begin(), parsed.Points.end(), coordinates->GetPointer(0));
  vtkNew<vtkPoints> points;
  points->SetData(coordinates);
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfTuples(static_cast<vtkIdType>(parsed.Offsets.size()));
  std::copy(parsed.Offsets.begin(), parsed.Offsets.end(), offsets->GetPointer(0));
  connectivity->SetNumberOfTuples(static_cast<vtkIdType>(parsed.Connectivity.size()));
  std::copy(parsed.Connectivity.begin(), parsed.Connectivity.end(), connectivity->GetPointer(0));
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);
  return NewPolyData(points, polys);
}

// ---------------------------------------------------------------- common
// Coordinates whose magnitude or spread the computations cannot carry: volume
// goes as L^3 and inertia as L^5 in double, squared distances as L^2 in the
// distance field's single-precision bounds, and a shape whose size is below
// the rounding of its own coordinates has no usable geometry. Refused with the
// range, instead of NaN or a failed eigen decomposition downstream.
constexpr double kMaxCoordinate = 1e15;
constexpr double kMinExtent = 1e-12;
constexpr double kMinRelativeExtent = 1e-9;

void CheckCoordinateRange(vtkPolyData* mesh)
{
  const vtkIdType n = mesh->GetNumberOfPoints();
  if (n == 0)
  {
    return;
  }
  double lo[3], hi[3];
  mesh->GetPoint(0, lo);
  mesh->GetPoint(0, hi);
  double largest = 0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    double p[3];
    mesh->GetPoint(i, p);
    for (int k = 0; k < 3; ++k)
    {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
      largest = std::max(largest, std::abs(p[k]));
    }
  }
  const double extent = std::max({ hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2] });
  auto number = [](double v)
  {
    std::ostringstream text;
    text << v;
    return text.str();
  };
  if (largest > kMaxCoordinate)
  {
    throw ReadError(vtkShapeSimErrorCode::BadInput,
      "coordinates up to " + number(largest) + " are beyond the supported range (|x| <= " +
        number(kMaxCoordinate) + "); rescale the mesh");
  }
  if (extent < kMinExtent || extent < kMinRelativeExtent * largest)
  {
    throw ReadError(vtkShapeSimErrorCode::BadInput,
      "the mesh spans only " + number(extent) + " (at coordinates up to " + number(largest) +
        "): below the supported size (>= " + number(kMinExtent) +
        " and >= " + number(kMinRelativeExtent) +
        " x the coordinates' magnitude); rescale or recentre the mesh");
  }
}

// Checks every mesh, whoever parsed it: finite points, ids in range, faces present.
void CheckAndDescribe(vtkPolyData* mesh, vtkIdType extraLines)
{
  const vtkIdType numberOfPoints = mesh->GetNumberOfPoints();
  for (vtkIdType i = 0; i < numberOfPoints; ++i)
  {
    double p[3];
    mesh->GetPoint(i, p);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    {
      throw ReadError("non-finite coordinate (NaN or inf) at point " + std::to_string(i));
    }
  }
  vtkCellArray* arrays[] = {
    mesh->GetVerts(), mesh->GetLines(), mesh->GetPolys(), mesh->GetStrips()
  };
  for (int a = 0; a < 4; ++a)
  {
    if (!arrays[a])
    {
      continue;
    }
    // The arrays themselves first (a reader may hand over offsets that
    // run past the connectivity): then every cell's indices.
    vtkDataArray* offsets = arrays[a]->GetOffsetsArray();
    vtkDataArray* connectivity = arrays[a]->GetConnectivityArray();
    const vtkIdType cells = offsets ? offsets->GetNumberOfTuples() - 1 : -1;
    const vtkIdType size = connectivity ? connectivity->GetNumberOfTuples() : 0;
    if (cells < 0 || (connectivity && connectivity->GetNumberOfComponents() != 1) ||
        offsets->GetNumberOfComponents() != 1)
    {
      if (cells < 0 && size == 0)
      {
        continue;
      }
      throw ReadError("malformed cell array (no offsets)");
    }
    vtkIdType previous = 0;
    for (vtkIdType c = 0; c <= cells; ++c)
    {
      const double offset = offsets->GetComponent(c, 0);
      if ((c == 0 && offset != 0) || offset < static_cast<double>(previous) ||
          offset > static_cast<double>(size))
      {
        throw ReadError("cell " + std::to_string(c) + ": offset " +
                        std::to_string(vtkShapeSimMeshParsing::ToInteger(offset)) +
                        " out of order or past the connectivity (" + std::to_string(size) +
                        " entries)");
      }
      if (c > 0)
      {
        const vtkIdType current = static_cast<vtkIdType>(offset);
        if (a == 2 && current - previous < 3)
        {
          throw ReadError("face " + std::to_string(c - 1) + " has only " +
                          std::to_string(current - previous) + " vertices");
        }
        for (vtkIdType k = previous; k < current; ++k)
        {
          const double id = connectivity->GetComponent(k, 0);
          if (!(id >= 0 && id < static_cast<double>(numberOfPoints)))
          {
            throw ReadError("cell " + std::to_string(c - 1) + ": point index " +
                            std::to_string(vtkShapeSimMeshParsing::ToInteger(id)) +
                            " out of range (" + std::to_string(numberOfPoints) + " points)");
          }
        }
      }
      previous = static_cast<vtkIdType>(offset);
    }
    if (previous != size)
    {
      throw ReadError("cell array's offsets end at " + std::to_string(previous) + " of " +
                      std::to_string(size) + " connectivity entries");
    }
  }
  CheckCoordinateRange(mesh);
  if (mesh->GetNumberOfPolys() + mesh->GetNumberOfStrips() == 0)
  {
    const vtkIdType lines = mesh->GetNumberOfLines() + extraLines;
    if (numberOfPoints == 0)
    {
      throw ReadError(vtkShapeSimErrorCode::BadInput, "no points and no faces (empty mesh)");
    }
    if (lines > 0)
    {
      throw ReadError(vtkShapeSimErrorCode::BadInput,
        "has " + std::to_string(lines) + " lines but no faces (wireframe)");
    }
    throw ReadError(vtkShapeSimErrorCode::BadInput,
      "has " + std::to_string(numberOfPoints) + " points but no faces");
  }
}

// Triangles only, points in double precision, no lines or vertices.
vtkSmartPointer<vtkPolyData> ToDoubleTriangles(vtkPolyData* mesh)
{
  auto surface = vtkSmartPointer<vtkPolyData>::New();
  surface->SetPoints(mesh->GetPoints());
  surface->SetPolys(mesh->GetPolys());
  surface->SetStrips(mesh->GetStrips());
  if (!vtkShapeSimTriangles::HasOnlyTriangles(mesh))
  {
    vtkNew<vtkTriangleFilter> triangulate;
    triangulate->SetInputData(surface);
    triangulate->PassVertsOff();
    triangulate->PassLinesOff();
    triangulate->Update();
    surface = vtkSmartPointer<vtkPolyData>::New();
    surface->SetPoints(triangulate->GetOutput()->GetPoints());
    surface->SetPolys(triangulate->GetOutput()->GetPolys());
  }
  if (surface->GetPoints()->GetDataType() != VTK_DOUBLE)
  {
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->DeepCopy(surface->GetPoints());
    surface->SetPoints(points);
  }
  return surface;
}
}

vtkShapeSimMeshReader::vtkShapeSimMeshReader()
{
  this->SetNumberOfInputPorts(0);
}

vtkShapeSimMeshReader::~vtkShapeSimMeshReader()
{
  this->SetFileName(nullptr);
}

bool vtkShapeSimMeshReader::IsSupportedExtension(const std::string& path)
{
  const std::string ext = Extension(path);
  return ext == ".stl" || ext == ".ply" || ext == ".obj" || ext == ".off" || ext == ".vtp" ||
         ext == ".vtk";
}

int vtkShapeSimMeshReader::RequestData(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector);
  this->Format.clear();
  const std::string path = this->FileName ? this->FileName : "";
  try
  {
    if (path.empty())
    {
      throw ReadError(vtkErrorCode::NoFileNameError, "no file name given");
    }
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (!std::filesystem::exists(status))
    {
      throw ReadError(vtkErrorCode::FileNotFoundError, "no such file");
    }
    if (std::filesystem::is_directory(status))
    {
      throw ReadError(vtkErrorCode::CannotOpenFileError, "is a directory, not a mesh file");
    }
    if (!std::filesystem::is_regular_file(status))
    {
      throw ReadError(vtkErrorCode::CannotOpenFileError, "not a regular file");
    }
    const std::string ext = Extension(path);
    if (!IsSupportedExtension(path))
    {
      throw ReadError(vtkErrorCode::UnrecognizedFileTypeError,
        "unknown extension '" + ext + "' (supported: .stl .ply .obj .off .vtp .vtk, any case)");
    }
    const std::uintmax_t size = std::filesystem::file_size(path, error);
    if (error)
    {
      throw ReadError(vtkErrorCode::CannotOpenFileError, "cannot determine the file size");
    }
    if (size == 0)
    {
      throw ReadError(vtkErrorCode::PrematureEndOfFileError, "empty file (0 bytes)");
    }
    std::string data = ReadWholeFile(path, size);
    // A binary STL is told by its size alone; everything else may be text
    // written with a byte-order mark or in UTF-16.
    const bool binaryStl =
      ext == ".stl" && data.size() >= 84 &&
      data.size() ==
        84 + 50 * static_cast<std::uint64_t>(
                    static_cast<unsigned char>(data[80]) |
                    (static_cast<unsigned char>(data[81]) << 8) |
                    (static_cast<unsigned char>(data[82]) << 16) |
                    (static_cast<std::uint32_t>(static_cast<unsigned char>(data[83])) << 24));
    if (!binaryStl)
    {
      DecodeText(data, ext == ".obj" || ext == ".off");
    }

    vtkSmartPointer<vtkPolyData> mesh;
    vtkIdType extraLines = 0;
    if (ext == ".stl")
    {
      mesh = ReadStl(data, this->Format);
    }
    else if (ext == ".obj")
    {
      this->Format = "obj";
      mesh = ReadObj(data, extraLines);
    }
    else if (ext == ".ply" || ext == ".off" || ext == ".vtk")
    {
      this->Format = ext.substr(1);
      vtkShapeSimMeshParsing::ParsedMesh parsed =
        ext == ".ply"   ? vtkShapeSimMeshParsing::ParsePly(data)
        : ext == ".off" ? vtkShapeSimMeshParsing::ParseOff(data)
                        : vtkShapeSimMeshParsing::ParseLegacyVtk(data);
      extraLines = parsed.Lines;
      mesh = ToPolyData(std::move(parsed));
    }
    else
    {
      this->Format = "vtp";
      vtkShapeSimMeshParsing::ParsedMesh parsed = vtkShapeSimMeshParsing::ParseVtp(data);
      extraLines = parsed.Lines;
      mesh = ToPolyData(std::move(parsed));
    }
    if (!mesh || !mesh->GetPoints())
    {
      throw ReadError(vtkShapeSimErrorCode::BadInput, "no points and no faces (empty mesh)");
    }
    CheckAndDescribe(mesh, extraLines);
    output->ShallowCopy(ToDoubleTriangles(mesh));
    if (output->GetNumberOfPolys() == 0)
    {
      throw ReadError(
        vtkShapeSimErrorCode::BadInput, "no face survives triangulation (all faces degenerate)");
    }
  }
  catch (const ReadError& e)
  {
    output->Initialize();
    vtkErrorMacro(<< e.what());
    this->SetErrorCode(e.Code);
    return 0;
  }
  catch (const std::bad_alloc&)
  {
    output->Initialize();
    vtkErrorMacro("out of memory while reading");
    this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
    return 0;
  }
  this->SetErrorCode(vtkErrorCode::NoError);
  return 1;
}

void vtkShapeSimMeshReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "Format: " << this->Format << "\n";
}
