#include "vtkShapeSimMeshReader.h"
#include "vtkShapeSimTriangles.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPLYReader.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataReader.h"
#include "vtkSmartPointer.h"
#include "vtkTriangleFilter.h"
#include "vtkXMLPolyDataReader.h"

// GCC 12 reports a false -Wmaybe-uninitialized inside OpenMesh's property
// containers when they are inlined here; not ours to fix.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/ImporterT.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <unordered_map>
#include <vector>

vtkStandardNewMacro(vtkShapeSimMeshReader);

namespace
{
// A defect of the file; becomes the reader's one-line error message.
struct ReadError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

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
    throw ReadError("cannot open file for reading");
  }
  std::string data(static_cast<size_t>(size), '\0');
  in.read(data.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size)
  {
    throw ReadError("could not read the whole file");
  }
  return data;
}

// Strict number parsing: the whole token must be a number.
bool ParseDouble(std::string_view token, double& value)
{
  if (!token.empty() && token.front() == '+')
  {
    token.remove_prefix(1);
  }
  const char* end = token.data() + token.size();
  auto result = std::from_chars(token.data(), end, value);
  return result.ec == std::errc() && result.ptr == end && !token.empty();
}

bool ParseInt(std::string_view token, long long& value)
{
  if (!token.empty() && token.front() == '+')
  {
    token.remove_prefix(1);
  }
  const char* end = token.data() + token.size();
  auto result = std::from_chars(token.data(), end, value);
  return result.ec == std::errc() && result.ptr == end && !token.empty();
}

// Splits text into lines (LF or CRLF) and lines into whitespace tokens.
std::vector<std::string_view> Tokens(std::string_view line)
{
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size())
  {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i])))
    {
      ++i;
    }
    size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j])))
    {
      ++j;
    }
    if (j > i)
    {
      tokens.push_back(line.substr(i, j - i));
    }
    i = j;
  }
  return tokens;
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

std::string LineRef(size_t line)
{
  return "line " + std::to_string(line) + ": ";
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
    throw ReadError("truncated binary STL: " + std::to_string(data.size()) +
                    " bytes, shorter than the 84-byte header");
  }
  std::uint32_t count = 0;
  std::memcpy(&count, data.data() + 80, 4);
  // Check the declared count against the file size before allocating.
  const std::uint64_t needed = 84 + 50 * static_cast<std::uint64_t>(count);
  if (needed > data.size())
  {
    throw ReadError("truncated binary STL: header claims " + std::to_string(count) +
                    " triangles (" + std::to_string(needed) + " bytes) but the file has " +
                    std::to_string(data.size()) + " bytes");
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
    throw ReadError(LineRef(lastLine) + "file ends inside a facet (truncated ascii STL)");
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

// ---------------------------------------------------------------- PLY
// Checks the header's element counts against the file size (vtkPLYReader
// allocates them up front) and, for ascii bodies, that every token is a number
// (vtkPLYReader turns text into 0 silently). vtkPLYReader also stores points as
// float: when x/y/z are declared double (and the vertex element is the first,
// fixed-size one, the usual layout), their double values are returned.
std::vector<double> PrecheckPly(const std::string& data)
{
  const size_t headerEnd = data.find("end_header");
  if (data.compare(0, 3, "ply") != 0)
  {
    throw ReadError("not a PLY file (no 'ply' magic)");
  }
  if (headerEnd == std::string::npos)
  {
    throw ReadError("PLY header has no 'end_header'");
  }
  size_t bodyStart = data.find('\n', headerEnd);
  bodyStart = bodyStart == std::string::npos ? data.size() : bodyStart + 1;

  struct Element
  {
    std::string Name;
    std::uint64_t Count = 0;
    std::uint64_t FixedBytes = 0;   // scalar properties
    std::uint64_t MinListBytes = 0; // list properties, at their smallest
    std::uint64_t MinTokens = 0;
    std::vector<std::pair<std::string, std::string>> Scalars; // (type, name)
    bool HasList = false;
  };
  std::vector<Element> elements;
  std::string format;
  auto typeSize = [](const std::string& type) -> int
  {
    static const std::unordered_map<std::string, int> sizes{ { "char", 1 },
      { "int8", 1 },
      { "uchar", 1 },
      { "uint8", 1 },
      { "short", 2 },
      { "int16", 2 },
      { "ushort", 2 },
      { "uint16", 2 },
      { "int", 4 },
      { "int32", 4 },
      { "uint", 4 },
      { "uint32", 4 },
      { "float", 4 },
      { "float32", 4 },
      { "double", 8 },
      { "float64", 8 } };
    auto found = sizes.find(type);
    return found == sizes.end() ? 0 : found->second;
  };
  bool hasX = false;
  ForEachLine(std::string_view(data).substr(0, bodyStart),
    [&](std::string_view line, size_t number)
    {
      const auto tokens = Tokens(line);
      if (tokens.empty())
      {
        return;
      }
      if (tokens[0] == "format" && tokens.size() >= 2)
      {
        format = std::string(tokens[1]);
      }
      else if (tokens[0] == "element")
      {
        long long count = 0;
        if (tokens.size() != 3 || !ParseInt(tokens[2], count) || count < 0)
        {
          throw ReadError(LineRef(number) + "malformed PLY element line");
        }
        elements.push_back(
          { std::string(tokens[1]), static_cast<std::uint64_t>(count), 0, 0, 0, {}, false });
      }
      else if (tokens[0] == "property")
      {
        if (elements.empty())
        {
          throw ReadError(LineRef(number) + "PLY property before any element");
        }
        Element& element = elements.back();
        if (tokens.size() == 5 && tokens[1] == "list")
        {
          const int countSize = typeSize(std::string(tokens[2]));
          const int itemSize = typeSize(std::string(tokens[3]));
          if (!countSize || !itemSize)
          {
            throw ReadError(LineRef(number) + "unknown PLY property type");
          }
          const bool isFace = tokens[4].find("vertex_ind") != std::string_view::npos;
          element.MinListBytes += countSize + (isFace ? 3 * itemSize : 0);
          element.HasList = true;
          element.MinTokens += isFace ? 4 : 1;
        }
        else if (tokens.size() == 3)
        {
          const int size = typeSize(std::string(tokens[1]));
          if (!size)
          {
            throw ReadError(
              LineRef(number) + "unknown PLY property type '" + std::string(tokens[1]) + "'");
          }
          element.FixedBytes += size;
          element.MinTokens += 1;
          element.Scalars.emplace_back(std::string(tokens[1]), std::string(tokens[2]));
          if (element.Name == "vertex" && tokens[2] == "x")
          {
            hasX = true;
          }
        }
        else
        {
          throw ReadError(LineRef(number) + "malformed PLY property line");
        }
      }
    });
  std::uint64_t vertices = 0, faces = 0;
  for (const auto& element : elements)
  {
    vertices = element.Name == "vertex" ? element.Count : vertices;
    faces = element.Name == "face" ? element.Count : faces;
  }
  if (vertices == 0)
  {
    throw ReadError(faces ? "PLY file has faces but no vertices" : "PLY file has no vertices");
  }
  if (!hasX)
  {
    throw ReadError("PLY vertex element has no x/y/z properties");
  }
  const std::uint64_t bodySize = data.size() - bodyStart;
  const std::string declared = "header declares " + std::to_string(vertices) + " vertices and " +
                               std::to_string(faces) + " faces";
  if (format == "binary_little_endian" || format == "binary_big_endian")
  {
    long double needed = 0;
    for (const auto& element : elements)
    {
      needed +=
        static_cast<long double>(element.Count) * (element.FixedBytes + element.MinListBytes);
    }
    if (needed > bodySize)
    {
      throw ReadError("truncated PLY: " + declared + " (at least " +
                      std::to_string(static_cast<std::uint64_t>(needed)) +
                      " bytes) but the body has " + std::to_string(bodySize) + " bytes");
    }
  }
  else if (format == "ascii")
  {
    long double needed = 0;
    for (const auto& element : elements)
    {
      needed += static_cast<long double>(element.Count) * element.MinTokens;
    }
    std::uint64_t tokens = 0;
    ForEachLine(std::string_view(data).substr(bodyStart),
      [&](std::string_view line, size_t number)
      {
        for (auto token : Tokens(line))
        {
          double value;
          if (!ParseDouble(token, value))
          {
            throw ReadError("PLY body line " + std::to_string(number) + ": non-numeric value '" +
                            std::string(token.substr(0, 40)) + "'");
          }
          ++tokens;
        }
      });
    if (needed > tokens)
    {
      throw ReadError("truncated PLY: " + declared + " (at least " +
                      std::to_string(static_cast<std::uint64_t>(needed)) +
                      " values) but the body has " + std::to_string(tokens));
    }
  }
  else
  {
    throw ReadError("unknown PLY format '" + format + "'");
  }

  // Double-precision coordinates, read here because vtkPLYReader keeps floats.
  std::vector<double> coordinates;
  const Element& first = elements.front();
  int axis[3] = { -1, -1, -1 };
  bool anyDouble = false;
  for (size_t k = 0; k < first.Scalars.size(); ++k)
  {
    const auto& [type, name] = first.Scalars[k];
    const int a = name == "x" ? 0 : (name == "y" ? 1 : (name == "z" ? 2 : -1));
    if (a >= 0)
    {
      axis[a] = static_cast<int>(k);
      anyDouble = anyDouble || type == "double" || type == "float64";
    }
  }
  auto isReal = [&](int a)
  {
    const std::string& type = first.Scalars[axis[a]].first;
    return type == "double" || type == "float64" || type == "float" || type == "float32";
  };
  if (first.Name != "vertex" || first.HasList || !anyDouble || axis[0] < 0 || axis[1] < 0 ||
      axis[2] < 0 || !isReal(0) || !isReal(1) || !isReal(2))
  {
    return coordinates;
  }
  coordinates.reserve(3 * vertices);
  if (format == "ascii")
  {
    std::uint64_t row = 0;
    ForEachLine(std::string_view(data).substr(bodyStart),
      [&](std::string_view line, size_t)
      {
        if (row >= vertices)
        {
          return;
        }
        const auto tokens = Tokens(line);
        if (tokens.size() < first.Scalars.size())
        {
          return; // blank line
        }
        for (int a = 0; a < 3; ++a)
        {
          double value = 0;
          ParseDouble(tokens[axis[a]], value);
          coordinates.push_back(value);
        }
        ++row;
      });
    return coordinates;
  }
  std::vector<size_t> offset(first.Scalars.size(), 0);
  for (size_t k = 1; k < first.Scalars.size(); ++k)
  {
    offset[k] = offset[k - 1] + typeSize(first.Scalars[k - 1].first);
  }
  const bool swap = format == "binary_big_endian";
  auto load = [&](const char* at, const std::string& type) -> double
  {
    const int size = typeSize(type);
    unsigned char bytes[8];
    std::memcpy(bytes, at, size);
    if (swap)
    {
      std::reverse(bytes, bytes + size);
    }
    if (type == "double" || type == "float64")
    {
      double v;
      std::memcpy(&v, bytes, 8);
      return v;
    }
    float v;
    std::memcpy(&v, bytes, 4);
    return v;
  };
  for (std::uint64_t i = 0; i < vertices; ++i)
  {
    const char* record = data.data() + bodyStart + i * first.FixedBytes;
    for (int a = 0; a < 3; ++a)
    {
      coordinates.push_back(load(record + offset[axis[a]], first.Scalars[axis[a]].first));
    }
  }
  return coordinates;
}

// Runs a VTK reader, turning its error events into a ReadError.
template<typename Reader>
vtkSmartPointer<vtkPolyData> RunVtkReader(Reader* reader, const std::string& what)
{
  vtkNew<vtkShapeSimErrorObserver> observer;
  observer->ObserveErrorsOf(reader);
  reader->Update();
  if (observer->HasErrors() || reader->GetErrorCode() != vtkErrorCode::NoError)
  {
    const std::string first = observer->GetFirstError();
    throw ReadError(what + " failed" + (first.empty() ? std::string() : ": " + first));
  }
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  mesh->ShallowCopy(reader->GetOutput());
  return mesh;
}

// ---------------------------------------------------------------- OFF
// Collects faces as given: OpenMesh's own mesh refuses non-manifold faces
// ("complex edge"), and the validator, not the reader, must see and judge them.
using OffMesh = OpenMesh::PolyMesh_ArrayKernelT<>;
class OffImporter : public OpenMesh::IO::ImporterT<OffMesh>
{
public:
  using Base = OpenMesh::IO::ImporterT<OffMesh>;
  explicit OffImporter(OffMesh& mesh)
    : Base(mesh)
  {
  }
  OpenMesh::FaceHandle add_face(const VHandles& indices) override
  {
    std::vector<long long> face;
    for (const auto& handle : indices)
    {
      face.push_back(handle.idx());
    }
    this->Faces.push_back(std::move(face));
    return OpenMesh::FaceHandle(); // nothing is stored per face
  }
  void add_face_texcoords(OpenMesh::FaceHandle,
    OpenMesh::VertexHandle,
    const std::vector<OpenMesh::Vec2f>&) override
  {
  }
  void add_face_texcoords(OpenMesh::FaceHandle,
    OpenMesh::VertexHandle,
    const std::vector<OpenMesh::Vec3f>&) override
  {
  }
  void set_face_texindex(OpenMesh::FaceHandle, int) override {}
  size_t n_faces() const override { return this->Faces.size(); }
  std::vector<std::vector<long long>> Faces;
};

// OpenMesh's OFF parser loops forever on some comment placements, turns text
// into zeros and reads coordinates as float; so comments are stripped and every
// ascii line is checked here (keeping the coordinates in double precision), and
// OpenMesh reads the cleaned text.
std::string CleanAsciiOff(const std::string& data,
  long long& vertices,
  long long& faces,
  std::vector<double>& coordinates)
{
  std::vector<std::pair<std::vector<std::string_view>, size_t>> lines;
  std::string cleaned;
  ForEachLine(data,
    [&](std::string_view line, size_t number)
    {
      const size_t hash = line.find('#');
      auto tokens = Tokens(hash == std::string_view::npos ? line : line.substr(0, hash));
      if (!tokens.empty())
      {
        lines.emplace_back(std::move(tokens), number);
      }
    });
  if (lines.empty() || lines[0].first[0].find("OFF") == std::string_view::npos)
  {
    throw ReadError("not an OFF file (no OFF keyword)");
  }
  // The counts follow the keyword, on its line or the next.
  std::vector<std::string_view> counts(lines[0].first.begin() + 1, lines[0].first.end());
  size_t next = 1;
  if (counts.empty() && lines.size() > 1)
  {
    counts = lines[1].first;
    next = 2;
  }
  if (counts.size() < 2 || !ParseInt(counts[0], vertices) || !ParseInt(counts[1], faces) ||
      vertices < 0 || faces < 0)
  {
    throw ReadError("malformed OFF header (expected vertex and face counts)");
  }
  if (vertices == 0)
  {
    throw ReadError("OFF file has no vertices");
  }
  // Check the declared counts against the file size before anything is reserved.
  if (6.0L * vertices + 8.0L * faces > data.size())
  {
    throw ReadError("truncated OFF: header declares " + std::to_string(vertices) +
                    " vertices and " + std::to_string(faces) + " faces, more than " +
                    std::to_string(data.size()) + " bytes can hold");
  }
  if (lines.size() < next + static_cast<size_t>(vertices + faces))
  {
    throw ReadError("truncated OFF: header declares " + std::to_string(vertices) +
                    " vertices and " + std::to_string(faces) + " faces, the file has " +
                    std::to_string(lines.size() - next) + " data lines");
  }
  cleaned = "OFF\n";
  for (auto token : counts)
  {
    cleaned += std::string(token) + " ";
  }
  cleaned += "\n";
  for (size_t i = next; i < lines.size(); ++i)
  {
    const auto& [tokens, number] = lines[i];
    const bool isVertex = i < next + static_cast<size_t>(vertices);
    const bool isFace = !isVertex && i < next + static_cast<size_t>(vertices + faces);
    if (!isVertex && !isFace)
    {
      break; // trailing data is ignored
    }
    for (size_t k = 0; k < tokens.size(); ++k)
    {
      double value;
      if (!ParseDouble(tokens[k], value))
      {
        throw ReadError(LineRef(number) + "non-numeric value '" + std::string(tokens[k]) + "'");
      }
      if (isVertex && k < 3)
      {
        if (!std::isfinite(value))
        {
          throw ReadError(LineRef(number) + "non-finite coordinate (NaN or inf)");
        }
        coordinates.push_back(value);
      }
    }
    if (isVertex && tokens.size() < 3)
    {
      throw ReadError(LineRef(number) + "a vertex needs 3 coordinates");
    }
    if (isFace)
    {
      long long n = 0;
      if (!ParseInt(tokens[0], n) || n < 3 || static_cast<size_t>(n) + 1 > tokens.size())
      {
        throw ReadError(LineRef(number) + "malformed face (needs a count of at least 3 and "
                                          "that many vertex indices)");
      }
      for (long long k = 1; k <= n; ++k)
      {
        long long index = 0;
        if (!ParseInt(tokens[k], index))
        {
          throw ReadError(
            LineRef(number) + "non-integer vertex index '" + std::string(tokens[k]) + "'");
        }
        if (index < 0 || index >= vertices)
        {
          throw ReadError(LineRef(number) + "vertex index " + std::to_string(index) +
                          " out of range (" + std::to_string(vertices) + " vertices)");
        }
      }
    }
    // Plain OFF for OpenMesh: coordinates and indices only (colours, normals
    // and texture coordinates would need matching reader options).
    const size_t keep = isVertex ? 3 : static_cast<size_t>(std::stoll(std::string(tokens[0]))) + 1;
    for (size_t k = 0; k < keep; ++k)
    {
      cleaned.append(tokens[k].data(), tokens[k].size()).push_back(' ');
    }
    cleaned += "\n";
  }
  return cleaned;
}

vtkSmartPointer<vtkPolyData> ReadOff(const std::string& path, const std::string& data)
{
  long long vertices = -1, faces = -1;
  const bool binary = data.find("BINARY") < std::min<size_t>(data.size(), 64);
  std::string cleaned;
  std::vector<double> coordinates;
  if (binary)
  {
    // Binary OFF stores int32 counts after "OFF BINARY\n".
    const size_t at = data.find('\n');
    if (at == std::string::npos || at + 13 > data.size())
    {
      throw ReadError("truncated binary OFF header");
    }
    std::uint32_t raw[2];
    std::memcpy(raw, data.data() + at + 1, sizeof raw);
    // The format is big-endian.
    auto swap = [](std::uint32_t v)
    { return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24); };
    vertices = swap(raw[0]);
    faces = swap(raw[1]);
    if (12.0L * vertices + 16.0L * faces > data.size())
    {
      throw ReadError("truncated binary OFF: header declares " + std::to_string(vertices) +
                      " vertices and " + std::to_string(faces) + " faces, more than " +
                      std::to_string(data.size()) + " bytes can hold");
    }
  }
  else
  {
    cleaned = CleanAsciiOff(data, vertices, faces, coordinates);
  }

  OffMesh mesh;
  OffImporter importer(mesh);
  OpenMesh::IO::Options options;
  // OpenMesh reports through its own log streams; keep them off the terminal.
  omerr().disable();
  omout().disable();
  omlog().disable();
  bool ok = false;
  if (binary)
  {
    ok = OpenMesh::IO::IOManager().read(path, importer, options);
  }
  else
  {
    std::istringstream stream(cleaned);
    ok = OpenMesh::IO::IOManager().read(stream, "off", importer, options);
  }
  if (!ok)
  {
    throw ReadError("OpenMesh could not parse the OFF file");
  }
  if (static_cast<long long>(mesh.n_vertices()) != vertices ||
      static_cast<long long>(importer.Faces.size()) != faces)
  {
    throw ReadError("malformed OFF: read " + std::to_string(mesh.n_vertices()) + " of " +
                    std::to_string(vertices) + " vertices and " +
                    std::to_string(importer.Faces.size()) + " of " + std::to_string(faces) +
                    " faces");
  }
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(vertices);
  for (const auto& vh : mesh.vertices())
  {
    const auto& p = mesh.point(vh);
    const size_t i = 3 * static_cast<size_t>(vh.idx());
    if (i + 2 < coordinates.size())
    {
      points->SetPoint(vh.idx(), coordinates[i], coordinates[i + 1], coordinates[i + 2]);
    }
    else
    {
      points->SetPoint(vh.idx(), p[0], p[1], p[2]); // binary OFF stores float32
    }
  }
  vtkNew<vtkCellArray> polys;
  std::vector<vtkIdType> ids;
  for (size_t f = 0; f < importer.Faces.size(); ++f)
  {
    ids.clear();
    for (long long index : importer.Faces[f])
    {
      if (index < 0 || index >= vertices)
      {
        throw ReadError("OFF face " + std::to_string(f) + ": vertex index " +
                        std::to_string(index) + " out of range (" + std::to_string(vertices) +
                        " vertices)");
      }
      ids.push_back(static_cast<vtkIdType>(index));
    }
    if (ids.size() < 3)
    {
      throw ReadError("OFF face " + std::to_string(f) + " has fewer than 3 vertices");
    }
    polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
  }
  return NewPolyData(points, polys);
}

// ---------------------------------------------------------------- VTK/VTP
// Both VTK readers allocate the declared counts: bound them by the file size
// (zlib compresses at most ~1032:1, hence the factor for VTP).
void PrecheckDeclaredCounts(const std::string& data,
  const std::vector<std::string>& keys,
  bool xmlAttributes,
  long double bytesPerItemFloor)
{
  const std::string_view head(data.data(), std::min<size_t>(data.size(), 1 << 20));
  for (const auto& key : keys)
  {
    size_t at = 0;
    while ((at = head.find(key, at)) != std::string_view::npos)
    {
      size_t p = at + key.size();
      if (xmlAttributes)
      {
        p = head.find('"', p);
        p = p == std::string_view::npos ? head.size() : p + 1;
      }
      while (p < head.size() && head[p] == ' ')
      {
        ++p;
      }
      size_t q = p;
      while (q < head.size() && std::isdigit(static_cast<unsigned char>(head[q])))
      {
        ++q;
      }
      long double count = 0;
      for (size_t k = p; k < q && k < p + 30; ++k)
      {
        count = count * 10 + (head[k] - '0');
      }
      if (count * bytesPerItemFloor > static_cast<long double>(data.size()))
      {
        std::string label = key;
        label.erase(
          std::remove_if(
            label.begin(), label.end(), [](char c) { return c == '\n' || c == '=' || c == ' '; }),
          label.end());
        throw ReadError("declared " + label + " count " +
                        std::string(head.substr(p, std::min<size_t>(q - p, 30))) +
                        " is more than the file's " + std::to_string(data.size()) +
                        " bytes can hold");
      }
      at = q;
    }
  }
}

vtkSmartPointer<vtkPolyData> ReadLegacyVtk(const std::string& path, const std::string& data)
{
  if (data.compare(0, 22, "# vtk DataFile Version") != 0)
  {
    throw ReadError("not a legacy VTK file (no '# vtk DataFile Version' line)");
  }
  // Ascii values take at least 2 bytes, binary at least 4.
  PrecheckDeclaredCounts(data,
    { "\nPOINTS ", "\nPOLYGONS ", "\nTRIANGLE_STRIPS ", "\nLINES ", "\nVERTICES " },
    false,
    2);
  vtkNew<vtkPolyDataReader> reader;
  reader->SetFileName(path.c_str());
  if (!reader->IsFilePolyData())
  {
    throw ReadError("legacy VTK file does not hold POLYDATA");
  }
  return RunVtkReader(reader.Get(), "VTK legacy reader");
}

vtkSmartPointer<vtkPolyData> ReadVtp(const std::string& path, const std::string& data)
{
  PrecheckDeclaredCounts(data,
    { "NumberOfPoints=", "NumberOfPolys=", "NumberOfStrips=", "NumberOfLines=", "NumberOfVerts=" },
    true,
    12.0L / 1100.0L);
  vtkNew<vtkXMLPolyDataReader> reader;
  if (!reader->CanReadFile(path.c_str()))
  {
    throw ReadError("not a VTK XML PolyData (.vtp) file");
  }
  reader->SetFileName(path.c_str());
  return RunVtkReader(reader.Get(), "VTK XML reader");
}

// ---------------------------------------------------------------- common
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
    auto it = vtk::TakeSmartPointer(arrays[a]->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
    {
      vtkIdType n;
      const vtkIdType* ids;
      it->GetCurrentCell(n, ids);
      for (vtkIdType k = 0; k < n; ++k)
      {
        if (ids[k] < 0 || ids[k] >= numberOfPoints)
        {
          throw ReadError("cell " + std::to_string(it->GetCurrentCellId()) + ": point index " +
                          std::to_string(ids[k]) + " out of range (" +
                          std::to_string(numberOfPoints) + " points)");
        }
      }
      if (a == 2 && n < 3)
      {
        throw ReadError("face " + std::to_string(it->GetCurrentCellId()) + " has only " +
                        std::to_string(n) + " vertices");
      }
    }
  }
  if (mesh->GetNumberOfPolys() + mesh->GetNumberOfStrips() == 0)
  {
    const vtkIdType lines = mesh->GetNumberOfLines() + extraLines;
    if (numberOfPoints == 0)
    {
      throw ReadError("no points and no faces (empty mesh)");
    }
    if (lines > 0)
    {
      throw ReadError("has " + std::to_string(lines) + " lines but no faces (wireframe)");
    }
    throw ReadError("has " + std::to_string(numberOfPoints) + " points but no faces");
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
  this->ErrorMessage.clear();
  this->Defect.clear();
  this->Format.clear();
  const std::string path = this->FileName ? this->FileName : "";
  try
  {
    if (path.empty())
    {
      throw ReadError("no file name given");
    }
    std::error_code error;
    const auto status = std::filesystem::status(path, error);
    if (!std::filesystem::exists(status))
    {
      throw ReadError("no such file");
    }
    if (std::filesystem::is_directory(status))
    {
      throw ReadError("is a directory, not a mesh file");
    }
    if (!std::filesystem::is_regular_file(status))
    {
      throw ReadError("not a regular file");
    }
    const std::string ext = Extension(path);
    if (!IsSupportedExtension(path))
    {
      throw ReadError(
        "unknown extension '" + ext + "' (supported: .stl .ply .obj .off .vtp .vtk, any case)");
    }
    const std::uintmax_t size = std::filesystem::file_size(path, error);
    if (error)
    {
      throw ReadError("cannot determine the file size");
    }
    if (size == 0)
    {
      throw ReadError("empty file (0 bytes)");
    }
    const std::string data = ReadWholeFile(path, size);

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
    else if (ext == ".ply")
    {
      this->Format = "ply";
      const std::vector<double> coordinates = PrecheckPly(data);
      vtkNew<vtkPLYReader> reader;
      reader->SetFileName(path.c_str());
      mesh = RunVtkReader(reader.Get(), "VTK PLY reader");
      if (mesh->GetPoints() &&
          coordinates.size() == 3 * static_cast<size_t>(mesh->GetNumberOfPoints()))
      {
        vtkNew<vtkPoints> points;
        points->SetDataTypeToDouble();
        points->SetNumberOfPoints(mesh->GetNumberOfPoints());
        for (vtkIdType i = 0; i < mesh->GetNumberOfPoints(); ++i)
        {
          points->SetPoint(i, coordinates.data() + 3 * i);
        }
        mesh->SetPoints(points);
      }
    }
    else if (ext == ".off")
    {
      this->Format = "off";
      mesh = ReadOff(path, data);
    }
    else if (ext == ".vtp")
    {
      this->Format = "vtp";
      mesh = ReadVtp(path, data);
    }
    else
    {
      this->Format = "vtk";
      mesh = ReadLegacyVtk(path, data);
    }
    if (!mesh || !mesh->GetPoints())
    {
      throw ReadError("no points and no faces (empty mesh)");
    }
    CheckAndDescribe(mesh, extraLines);
    output->ShallowCopy(ToDoubleTriangles(mesh));
    if (output->GetNumberOfPolys() == 0)
    {
      throw ReadError("no face survives triangulation (all faces degenerate)");
    }
  }
  catch (const ReadError& e)
  {
    this->Defect = e.what();
    this->ErrorMessage = (path.empty() ? std::string("<no file>") : path) + ": " + this->Defect;
    output->Initialize();
    this->SetErrorCode(vtkShapeSimErrorCode::BadInput);
    vtkErrorMacro(<< this->ErrorMessage);
    return 1;
  }
  catch (const std::bad_alloc&)
  {
    this->Defect = "out of memory while reading";
    this->ErrorMessage = path + ": " + this->Defect;
    output->Initialize();
    this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
    vtkErrorMacro(<< this->ErrorMessage);
    return 1;
  }
  this->SetErrorCode(vtkErrorCode::NoError);
  return 1;
}

void vtkShapeSimMeshReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "Format: " << this->Format << "\n";
  os << indent << "ErrorMessage: " << this->ErrorMessage << "\n";
}
