// OFF (Geomview's Object File Format), ascii and binary, parsed by ShapeSim
// itself. OpenMesh's reader looped forever on some comment placements, turned
// text into zeros, read coordinates as float, took a comment that said BINARY
// for a binary header and ignored 4OFF's homogeneous coordinate. Here:
// the keyword is [ST][C][N][4][n]OFF [BINARY]; `#` starts a comment anywhere
// in ascii; 4OFF coordinates are divided by their w (which must be finite and
// non-zero); nOFF must give dimension 3 (4 with the 4 prefix); colours,
// normals and texture coordinates after a vertex's coordinates or a face's
// indices are checked as numbers and dropped; counts are checked against the
// file size before anything is reserved. Binary OFF (big-endian int32 and
// float32, Geomview's layout) is read for plain OFF.
#include "vtkShapeSimMeshParsing.h"

#include <cmath>

namespace vtkShapeSimMeshParsing
{
namespace
{
struct OffKeyword
{
  bool Homogeneous = false; // 4OFF: x y z w
  bool Dimension = false;   // nOFF: the dimension follows
  bool Extras = false;      // ST, C or N: more values after the coordinates
  bool Binary = false;
};

bool ParseKeyword(std::string_view token, OffKeyword& keyword)
{
  if (token.size() < 3 || token.substr(token.size() - 3) != "OFF")
  {
    return false;
  }
  std::string_view prefix = token.substr(0, token.size() - 3);
  auto take = [&](std::string_view part)
  {
    if (prefix.substr(0, part.size()) == part)
    {
      prefix.remove_prefix(part.size());
      return true;
    }
    return false;
  };
  keyword.Extras |= take("ST");
  keyword.Extras |= take("C");
  keyword.Extras |= take("N");
  keyword.Homogeneous = take("4");
  keyword.Dimension = take("n");
  return prefix.empty();
}

// The ascii body as a stream of non-comment lines.
class OffLines
{
public:
  explicit OffLines(std::string_view data)
    : Data(data)
  {
  }
  // Tokens of the next line with content (comments removed); empty at the end.
  std::vector<std::string_view> Next()
  {
    while (this->Position < this->Data.size())
    {
      size_t end = this->Data.find('\n', this->Position);
      end = end == std::string_view::npos ? this->Data.size() : end;
      std::string_view line = this->Data.substr(this->Position, end - this->Position);
      this->Position = end + 1;
      ++this->Line;
      const size_t hash = line.find('#');
      if (hash != std::string_view::npos)
      {
        line = line.substr(0, hash);
      }
      auto tokens = Tokens(line);
      if (!tokens.empty())
      {
        return tokens;
      }
    }
    return {};
  }
  size_t GetLine() const { return this->Line; }
  size_t GetPosition() const { return std::min(this->Position, this->Data.size()); }

private:
  std::string_view Data;
  size_t Position = 0;
  size_t Line = 0;
};

std::uint64_t CheckCounts(long long vertices,
  long long faces,
  size_t bytes,
  double perVertex,
  double perFace)
{
  if (vertices == 0)
  {
    throw ReadError("OFF file has no vertices");
  }
  if (perVertex * static_cast<double>(vertices) + perFace * static_cast<double>(faces) >
      static_cast<double>(bytes))
  {
    throw ReadError(vtkErrorCode::PrematureEndOfFileError,
      "truncated OFF: header declares " + std::to_string(vertices) + " vertices and " +
        std::to_string(faces) + " faces, more than the " + std::to_string(bytes) +
        " bytes left can hold");
  }
  return static_cast<std::uint64_t>(vertices);
}

ParsedMesh ParseBinaryOff(std::string_view data, size_t bodyStart)
{
  size_t at = bodyStart;
  // Big-endian 32-bit ints and floats, as the format stores them.
  auto need = [&](const char* what)
  {
    if (data.size() - at < 4)
    {
      throw ReadError(vtkErrorCode::PrematureEndOfFileError,
        std::string("truncated binary OFF: the file ends inside ") + what);
    }
    at += 4;
    return data.data() + at - 4;
  };
  auto readInt = [&](const char* what) -> std::int64_t
  { return LoadBinary<std::int32_t>(need(what), true); };
  auto readFloat = [&](const char* what) -> double { return LoadBinary<float>(need(what), true); };
  const std::int64_t vertices = readInt("the counts");
  const std::int64_t faces = readInt("the counts");
  readInt("the counts"); // edges
  if (vertices < 0 || faces < 0)
  {
    throw ReadError("malformed binary OFF header (negative counts)");
  }
  CheckCounts(vertices, faces, data.size() - at, 12, 20);
  ParsedMesh mesh;
  mesh.Points.reserve(3 * static_cast<size_t>(vertices));
  for (std::int64_t v = 0; v < vertices; ++v)
  {
    for (int k = 0; k < 3; ++k)
    {
      const double value = readFloat("a vertex");
      if (!std::isfinite(value))
      {
        throw ReadError("non-finite coordinate (NaN or inf) at point " + std::to_string(v));
      }
      mesh.Points.push_back(value);
    }
  }
  mesh.Offsets.reserve(static_cast<size_t>(faces) + 1);
  for (std::int64_t f = 0; f < faces; ++f)
  {
    const std::int64_t n = readInt("a face");
    if (n < 3 || static_cast<std::uint64_t>(n) > (data.size() - at) / 4)
    {
      throw ReadError("binary OFF face " + std::to_string(f) + " declares " + std::to_string(n) +
                      " vertices (at least 3, and no more than the file holds)");
    }
    for (std::int64_t k = 0; k < n; ++k)
    {
      mesh.Connectivity.push_back(static_cast<vtkIdType>(readInt("a face")));
    }
    mesh.Offsets.push_back(static_cast<vtkIdType>(mesh.Connectivity.size()));
    const std::int64_t colours = readInt("a face's colour count");
    if (colours < 0 || colours > 4)
    {
      throw ReadError(
        "binary OFF face " + std::to_string(f) + ": bad colour count " + std::to_string(colours));
    }
    for (std::int64_t k = 0; k < colours; ++k)
    {
      readFloat("a face's colour");
    }
  }
  return mesh;
}
}

ParsedMesh ParseOff(std::string_view data)
{
  OffLines lines(data);
  auto header = lines.Next();
  OffKeyword keyword;
  if (header.empty() || !ParseKeyword(header[0], keyword))
  {
    throw ReadError("not an OFF file (no OFF keyword)");
  }
  size_t next = 1;
  if (header.size() > 1 && header[1] == "BINARY")
  {
    keyword.Binary = true;
    next = 2;
  }
  if (keyword.Binary)
  {
    if (keyword.Homogeneous || keyword.Dimension || keyword.Extras)
    {
      throw ReadError("binary OFF is read only without the ST/C/N/4/n prefixes");
    }
    // The binary body starts after the keyword line (no comments inside).
    return ParseBinaryOff(data, lines.GetPosition());
  }
  std::vector<std::string_view> counts(header.begin() + static_cast<long>(next), header.end());
  int dimension = keyword.Homogeneous ? 4 : 3;
  if (keyword.Dimension)
  {
    if (counts.empty())
    {
      counts = lines.Next();
    }
    long long n = 0;
    if (counts.empty() || !ParseInt(counts[0], n) || n != 3)
    {
      throw ReadError("nOFF with a dimension other than 3 is not a 3D surface");
    }
    counts.erase(counts.begin());
  }
  if (counts.empty())
  {
    counts = lines.Next();
  }
  long long vertices = 0, faces = 0;
  if (counts.size() < 2 || !ParseInt(counts[0], vertices) || !ParseInt(counts[1], faces) ||
      vertices < 0 || faces < 0)
  {
    throw ReadError("malformed OFF header (expected vertex and face counts)");
  }
  CheckCounts(vertices, faces, data.size() - lines.GetPosition(), 2.0 * dimension, 8);

  ParsedMesh mesh;
  mesh.Points.reserve(3 * static_cast<size_t>(vertices));
  mesh.Offsets.reserve(static_cast<size_t>(faces) + 1);
  for (long long v = 0; v < vertices; ++v)
  {
    const auto tokens = lines.Next();
    if (tokens.empty())
    {
      throw ReadError(vtkErrorCode::PrematureEndOfFileError,
        "truncated OFF: header declares " + std::to_string(vertices) +
          " vertices, the file ends after " + std::to_string(v));
    }
    if (tokens.size() < static_cast<size_t>(dimension))
    {
      throw ReadError(
        LineRef(lines.GetLine()) + "a vertex needs " + std::to_string(dimension) + " coordinates");
    }
    double x[4] = { 0, 0, 0, 1 };
    for (size_t k = 0; k < tokens.size(); ++k)
    {
      double value = 0;
      if (!ParseDouble(tokens[k], value))
      {
        throw ReadError(LineRef(lines.GetLine()) + "non-numeric value " + Quote(tokens[k]));
      }
      if (k < static_cast<size_t>(dimension))
      {
        if (!std::isfinite(value))
        {
          throw ReadError(LineRef(lines.GetLine()) + "non-finite coordinate (NaN or inf)");
        }
        x[k] = value;
      }
    }
    if (keyword.Homogeneous)
    {
      if (x[3] == 0)
      {
        throw ReadError(LineRef(lines.GetLine()) + "4OFF vertex with w = 0 (a point at infinity)");
      }
      for (int k = 0; k < 3; ++k)
      {
        x[k] /= x[3];
        if (!std::isfinite(x[k]))
        {
          throw ReadError(LineRef(lines.GetLine()) + "4OFF vertex overflows when divided by w");
        }
      }
    }
    mesh.Points.insert(mesh.Points.end(), x, x + 3);
  }
  for (long long f = 0; f < faces; ++f)
  {
    const auto tokens = lines.Next();
    if (tokens.empty())
    {
      throw ReadError(vtkErrorCode::PrematureEndOfFileError,
        "truncated OFF: header declares " + std::to_string(faces) + " faces, the file ends after " +
          std::to_string(f));
    }
    long long n = 0;
    if (!ParseInt(tokens[0], n) || n < 3 || static_cast<size_t>(n) + 1 > tokens.size())
    {
      throw ReadError(LineRef(lines.GetLine()) +
                      "malformed face (needs a count of at least 3 and that many vertex indices)");
    }
    for (size_t k = 1; k < tokens.size(); ++k)
    {
      if (k <= static_cast<size_t>(n))
      {
        long long index = 0;
        if (!ParseInt(tokens[k], index))
        {
          throw ReadError(
            LineRef(lines.GetLine()) + "non-integer vertex index " + Quote(tokens[k]));
        }
        if (index < 0 || index >= vertices)
        {
          throw ReadError(LineRef(lines.GetLine()) + "vertex index " + std::to_string(index) +
                          " out of range (" + std::to_string(vertices) + " vertices)");
        }
        mesh.Connectivity.push_back(static_cast<vtkIdType>(index));
      }
      else
      {
        double colour = 0;
        if (!ParseDouble(tokens[k], colour))
        {
          throw ReadError(LineRef(lines.GetLine()) + "non-numeric value " + Quote(tokens[k]));
        }
      }
    }
    mesh.Offsets.push_back(static_cast<vtkIdType>(mesh.Connectivity.size()));
  }
  return mesh;
}
}
