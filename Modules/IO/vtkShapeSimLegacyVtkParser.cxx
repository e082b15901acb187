// Legacy VTK POLYDATA (ascii and binary, the classic cell layout and VTK 5.1's
// OFFSETS/CONNECTIVITY), parsed by ShapeSim itself: vtkPolyDataReader trusts
// the sizes its section lines declare (allocating them, and reading cell
// counts past their arrays), so a POLYGONS size that disagrees with its
// counts, a size of 2^31-1, a lowercase `points 1e9` or a truncated file
// corrupted memory, ran for minutes or took gigabytes. Here every declared
// count is bounded by the bytes left before anything is reserved, every cell
// count is checked against its section's size (which must be used exactly),
// offsets must start at 0, never decrease and end at the connectivity size,
// and indices are checked against the points.
//
// Only the geometry is read: dataset FIELD data and METADATA blocks are
// skipped (checked for size), and reading stops at POINT_DATA / CELL_DATA,
// whose attributes ShapeSim does not use.
#include "vtkShapeSimMeshParsing.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace vtkShapeSimMeshParsing
{
namespace
{
std::string Upper(std::string_view text)
{
  std::string upper(text);
  std::transform(upper.begin(),
    upper.end(),
    upper.begin(),
    [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return upper;
}

// A legacy data type name (any case), false when unknown.
bool TypeFromName(std::string_view name, ScalarType& scalar)
{
  const std::string type = Upper(name);
  struct Entry
  {
    const char* Name;
    ScalarType Value;
  };
  static const Entry entries[] = { { "UNSIGNED_CHAR", ScalarType::UInt8 },
    { "CHAR", ScalarType::Int8 },
    { "SIGNED_CHAR", ScalarType::Int8 },
    { "UNSIGNED_SHORT", ScalarType::UInt16 },
    { "SHORT", ScalarType::Int16 },
    { "UNSIGNED_INT", ScalarType::UInt32 },
    { "INT", ScalarType::Int32 },
    { "UNSIGNED_LONG", ScalarType::UInt64 },
    { "LONG", ScalarType::Int64 },
    { "UNSIGNED_LONG_LONG", ScalarType::UInt64 },
    { "LONG_LONG", ScalarType::Int64 },
    { "VTKIDTYPE", ScalarType::Int64 },
    { "FLOAT", ScalarType::Float32 },
    { "DOUBLE", ScalarType::Float64 },
    { "VTKTYPEINT8", ScalarType::Int8 },
    { "VTKTYPEUINT8", ScalarType::UInt8 },
    { "VTKTYPEINT16", ScalarType::Int16 },
    { "VTKTYPEUINT16", ScalarType::UInt16 },
    { "VTKTYPEINT32", ScalarType::Int32 },
    { "VTKTYPEUINT32", ScalarType::UInt32 },
    { "VTKTYPEINT64", ScalarType::Int64 },
    { "VTKTYPEUINT64", ScalarType::UInt64 },
    { "VTKTYPEFLOAT32", ScalarType::Float32 },
    { "VTKTYPEFLOAT64", ScalarType::Float64 } };
  for (const auto& entry : entries)
  {
    if (type == entry.Name)
    {
      scalar = entry.Value;
      return true;
    }
  }
  return false;
}

class LegacyCursor
{
public:
  LegacyCursor(std::string_view data, bool binary)
    : Data(data)
    , Binary(binary)
  {
  }

  // The next non-blank line's tokens (empty at the end of the file).
  std::vector<std::string_view> NextLine()
  {
    while (this->Position < this->Data.size())
    {
      auto tokens = Tokens(this->RawLine());
      if (!tokens.empty())
      {
        return tokens;
      }
    }
    return {};
  }

  // `count` values of `type` (binary: big-endian, right after the section
  // line; ascii: tokens), each handed to `consume` as a double. `count` is
  // checked against the bytes left first.
  template<typename Consume>
  void ReadValues(std::uint64_t count,
    std::string_view type,
    const std::string& what,
    Consume&& consume)
  {
    ScalarType scalar;
    if (!TypeFromName(type, scalar))
    {
      throw ReadError(LineRef(this->Line) + "unknown data type " + Quote(type) + " for " + what);
    }
    const size_t size = SizeOf(scalar);
    const bool isFloat = !IsInteger(scalar);
    const std::uint64_t left = this->Data.size() - this->Position;
    const std::uint64_t perValue = this->Binary ? size : 2;
    if (count > (left + (this->Binary ? 0 : 1)) / perValue)
    {
      throw ReadError(LineRef(this->Line) + what + " declares " + std::to_string(count) +
                      " values, more than the " + std::to_string(left) +
                      " bytes left in the file can hold");
    }
    if (this->Binary)
    {
      // Big-endian on disk, as VTK writes it.
      ForEachBinaryValue(this->Data.data() + this->Position,
        static_cast<size_t>(count),
        scalar,
        true,
        [&](size_t, long double value) { consume(static_cast<double>(value)); });
      this->Position += static_cast<size_t>(count) * size;
      // The line end VTK writes after binary data.
      while (this->Position < this->Data.size() && this->Data[this->Position] == '\n')
      {
        ++this->Position;
        ++this->Line;
      }
      return;
    }
    TokenCursor tokens(this->Data, this->Position, this->Line);
    for (std::uint64_t i = 0; i < count; ++i)
    {
      const std::string_view token = tokens.Next();
      double value = 0;
      if (token.empty())
      {
        throw ReadError(vtkErrorCode::PrematureEndOfFileError,
          LineRef(tokens.GetLine()) + "truncated: the file ends inside " + what + " (" +
            std::to_string(i) + " of " + std::to_string(count) + " values)");
      }
      bool ok = false;
      if (isFloat)
      {
        ok = ParseDouble(token, value);
      }
      else
      {
        long long integer = 0;
        ok = ParseInt(token, integer);
        value = static_cast<double>(integer);
      }
      if (!ok)
      {
        throw ReadError(
          LineRef(tokens.GetLine()) + "non-numeric value " + Quote(token) + " in " + what);
      }
      consume(value);
    }
    this->Position = tokens.GetPosition();
    this->Line = tokens.GetLine();
    // The rest of the last value's line.
    const size_t end = this->Data.find('\n', this->Position);
    if (end != std::string_view::npos &&
        Tokens(this->Data.substr(this->Position, end - this->Position)).empty())
    {
      this->Position = end + 1;
      ++this->Line;
    }
  }

  // Skips lines up to and including the next blank one (a METADATA block).
  void SkipBlock()
  {
    while (this->Position < this->Data.size())
    {
      if (Tokens(this->RawLine()).empty())
      {
        return;
      }
    }
  }

  // Peeks at the first token of the next non-blank line without consuming it.
  std::string PeekKeyword()
  {
    const size_t position = this->Position;
    const size_t line = this->Line;
    const auto tokens = this->NextLine();
    this->Position = position;
    this->Line = line;
    return tokens.empty() ? std::string() : Upper(tokens[0]);
  }

  size_t GetLine() const { return this->Line; }
  void SetLine(size_t line) { this->Line = line; }

private:
  // The next line as it is, counted.
  std::string_view RawLine()
  {
    size_t end = this->Data.find('\n', this->Position);
    end = end == std::string_view::npos ? this->Data.size() : end;
    const std::string_view line = this->Data.substr(this->Position, end - this->Position);
    this->Position = std::min(end + 1, this->Data.size());
    ++this->Line;
    return line;
  }

  std::string_view Data;
  bool Binary;
  size_t Position = 0;
  size_t Line = 0;
};

std::uint64_t ParseCount(std::string_view token, size_t line, const std::string& what)
{
  long long value = 0;
  if (!ParseInt(token, value) || value < 0)
  {
    throw ReadError(LineRef(line) + "malformed " + what + " count " + Quote(token));
  }
  return static_cast<std::uint64_t>(value);
}

// One cell section as offsets + connectivity, in either layout, checked.
void ReadCells(LegacyCursor& cursor,
  const std::vector<std::string_view>& tokens,
  const std::string& keyword,
  std::vector<vtkIdType>& offsets,
  std::vector<vtkIdType>& connectivity)
{
  const size_t line = cursor.GetLine();
  if (tokens.size() != 3)
  {
    throw ReadError(LineRef(line) + "malformed " + keyword + " line");
  }
  const std::uint64_t first = ParseCount(tokens[1], line, keyword);
  const std::uint64_t second = ParseCount(tokens[2], line, keyword);
  offsets.assign(1, 0);
  connectivity.clear();
  if (cursor.PeekKeyword() == "OFFSETS")
  {
    // VTK 5.1: `first` offsets (cells + 1), `second` connectivity entries.
    auto offsetLine = cursor.NextLine();
    if (offsetLine.size() != 2)
    {
      throw ReadError(LineRef(cursor.GetLine()) + "malformed OFFSETS line");
    }
    std::vector<vtkIdType> read;
    cursor.ReadValues(first,
      offsetLine[1],
      keyword + " OFFSETS",
      [&](double value)
      {
        const vtkIdType offset = static_cast<vtkIdType>(ToInteger(value));
        if (!(value >= 0 && value <= static_cast<double>(second)) ||
            (!read.empty() && offset < read.back()) || (read.empty() && offset != 0))
        {
          throw ReadError(
            LineRef(cursor.GetLine()) + keyword + " offset " + std::to_string(ToInteger(value)) +
            " at cell " + std::to_string(read.size()) +
            " is out of order or beyond the connectivity size " + std::to_string(second));
        }
        read.push_back(offset);
      });
    if (first > 0 && static_cast<std::uint64_t>(read.back()) != second)
    {
      throw ReadError(LineRef(cursor.GetLine()) + keyword + " offsets end at " +
                      std::to_string(read.back()) + ", not at the connectivity size " +
                      std::to_string(second));
    }
    auto connectivityLine = cursor.NextLine();
    if (connectivityLine.size() != 2 || Upper(connectivityLine[0]) != "CONNECTIVITY")
    {
      throw ReadError(
        LineRef(cursor.GetLine()) + keyword + ": OFFSETS not followed by CONNECTIVITY");
    }
    cursor.ReadValues(second,
      connectivityLine[1],
      keyword + " CONNECTIVITY",
      [&](double value)
      {
        if (!(value >= 0 && value < 9.0e18))
        {
          throw ReadError(LineRef(cursor.GetLine()) + keyword + ": negative point index " +
                          std::to_string(ToInteger(value)));
        }
        connectivity.push_back(static_cast<vtkIdType>(ToInteger(value)));
      });
    if (!read.empty())
    {
      offsets = std::move(read);
    }
    return;
  }
  // Classic layout: `first` cells in `second` values (each cell: its count,
  // then its indices).
  if (first > second)
  {
    throw ReadError(LineRef(line) + keyword + " declares " + std::to_string(first) +
                    " cells in only " + std::to_string(second) + " values");
  }
  std::uint64_t remainingInCell = 0;
  std::uint64_t cells = 0;
  std::uint64_t index = 0;
  cursor.ReadValues(second,
    "int",
    keyword,
    [&](double value)
    {
      ++index;
      if (remainingInCell == 0)
      {
        if (!(value >= 0) || cells == first)
        {
          throw ReadError(LineRef(cursor.GetLine()) + keyword + " size " + std::to_string(second) +
                          " does not match its " + std::to_string(first) + " cells' counts");
        }
        const std::uint64_t count = static_cast<std::uint64_t>(ToInteger(value));
        if (count > second - index)
        {
          throw ReadError(LineRef(cursor.GetLine()) + keyword + " cell " + std::to_string(cells) +
                          " declares " + std::to_string(count) +
                          " points, past the section's size " + std::to_string(second));
        }
        ++cells;
        remainingInCell = count;
        if (count == 0)
        {
          offsets.push_back(static_cast<vtkIdType>(connectivity.size()));
        }
        return;
      }
      if (!(value >= 0))
      {
        throw ReadError(LineRef(cursor.GetLine()) + keyword + ": negative point index " +
                        std::to_string(ToInteger(value)));
      }
      connectivity.push_back(static_cast<vtkIdType>(ToInteger(value)));
      if (--remainingInCell == 0)
      {
        offsets.push_back(static_cast<vtkIdType>(connectivity.size()));
      }
    });
  if (cells != first)
  {
    throw ReadError(LineRef(cursor.GetLine()) + keyword + " size " + std::to_string(second) +
                    " does not match its " + std::to_string(first) + " cells' counts");
  }
}

// Skips a FIELD block: `arrays` arrays, each "name components tuples type"
// followed by its values (and, in 5.1 files, an optional METADATA block).
void SkipField(LegacyCursor& cursor, const std::vector<std::string_view>& tokens)
{
  if (tokens.size() != 3)
  {
    throw ReadError(LineRef(cursor.GetLine()) + "malformed FIELD line");
  }
  const std::uint64_t arrays = ParseCount(tokens[2], cursor.GetLine(), "FIELD array");
  for (std::uint64_t a = 0; a < arrays; ++a)
  {
    auto array = cursor.NextLine();
    if (array.size() != 4)
    {
      throw ReadError(LineRef(cursor.GetLine()) + "malformed FIELD array line");
    }
    const std::uint64_t components = ParseCount(array[1], cursor.GetLine(), "FIELD components");
    const std::uint64_t tuples = ParseCount(array[2], cursor.GetLine(), "FIELD tuples");
    if (components > 0 && tuples > (1ull << 62) / components)
    {
      throw ReadError(LineRef(cursor.GetLine()) + "FIELD array size overflows");
    }
    if (Upper(array[3]) == "STRING" || Upper(array[3]) == "BIT")
    {
      throw ReadError(LineRef(cursor.GetLine()) + "FIELD arrays of type " + Quote(array[3]) +
                      " are not supported");
    }
    cursor.ReadValues(components * tuples, array[3], "FIELD array", [](double) {});
    if (cursor.PeekKeyword() == "METADATA")
    {
      cursor.NextLine();
      cursor.SkipBlock();
    }
  }
}
}

ParsedMesh ParseLegacyVtk(std::string_view data)
{
  if (data.substr(0, 22) != "# vtk DataFile Version")
  {
    throw ReadError("not a legacy VTK file (no '# vtk DataFile Version' line)");
  }
  // Line 1 is the version, line 2 a free title, line 3 the encoding.
  size_t end1 = data.find('\n');
  size_t end2 = end1 == std::string_view::npos ? end1 : data.find('\n', end1 + 1);
  if (end2 == std::string_view::npos)
  {
    throw ReadError(vtkErrorCode::PrematureEndOfFileError,
      "truncated legacy VTK header (no title and encoding lines)");
  }
  size_t end3 = data.find('\n', end2 + 1);
  end3 = end3 == std::string_view::npos ? data.size() : end3;
  const auto encoding = Tokens(data.substr(end2 + 1, end3 - end2 - 1));
  if (encoding.size() != 1 || (Upper(encoding[0]) != "ASCII" && Upper(encoding[0]) != "BINARY"))
  {
    throw ReadError("line 3: legacy VTK encoding must be ASCII or BINARY");
  }
  const bool binary = Upper(encoding[0]) == "BINARY";
  LegacyCursor cursor(data.substr(std::min(end3 + 1, data.size())), binary);
  cursor.SetLine(3);

  auto dataset = cursor.NextLine();
  if (dataset.size() != 2 || Upper(dataset[0]) != "DATASET")
  {
    throw ReadError(LineRef(cursor.GetLine()) + "expected 'DATASET POLYDATA'");
  }
  if (Upper(dataset[1]) != "POLYDATA")
  {
    throw ReadError("legacy VTK file does not hold POLYDATA (DATASET " +
                    Quote(dataset[1]).substr(1, Quote(dataset[1]).size() - 2) + ")");
  }

  ParsedMesh mesh;
  bool sawPoints = false;
  bool sawSection[4] = { false, false, false, false };
  for (;;)
  {
    const auto tokens = cursor.NextLine();
    if (tokens.empty())
    {
      break;
    }
    const std::string keyword = Upper(tokens[0]);
    if (keyword == "POINT_DATA" || keyword == "CELL_DATA")
    {
      break; // attributes: not used
    }
    if (keyword == "FIELD")
    {
      SkipField(cursor, tokens);
    }
    else if (keyword == "METADATA")
    {
      cursor.SkipBlock();
    }
    else if (keyword == "POINTS")
    {
      if (sawPoints || tokens.size() != 3)
      {
        throw ReadError(LineRef(cursor.GetLine()) +
                        (sawPoints ? "second POINTS section" : "malformed POINTS line"));
      }
      sawPoints = true;
      const std::uint64_t count = ParseCount(tokens[1], cursor.GetLine(), "POINTS");
      if (count > (1ull << 60))
      {
        throw ReadError(
          LineRef(cursor.GetLine()) + "POINTS count " + std::to_string(count) + " is absurd");
      }
      cursor.ReadValues(3 * count,
        tokens[2],
        "POINTS",
        [&](double value)
        {
          if (!std::isfinite(value))
          {
            throw ReadError("non-finite coordinate (NaN or inf) at point " +
                            std::to_string(mesh.Points.size() / 3));
          }
          mesh.Points.push_back(value);
        });
    }
    else if (keyword == "POLYGONS" || keyword == "TRIANGLE_STRIPS" || keyword == "LINES" ||
             keyword == "VERTICES")
    {
      const int section = keyword == "POLYGONS"          ? 0
                          : keyword == "TRIANGLE_STRIPS" ? 1
                          : keyword == "LINES"           ? 2
                                                         : 3;
      if (sawSection[section])
      {
        throw ReadError(LineRef(cursor.GetLine()) + "second " + keyword + " section");
      }
      sawSection[section] = true;
      std::vector<vtkIdType> offsets, connectivity;
      ReadCells(cursor, tokens, keyword, offsets, connectivity);
      const size_t cells = offsets.size() - 1;
      if (section == 2)
      {
        mesh.Lines += static_cast<vtkIdType>(cells);
      }
      for (size_t c = 0; c < cells && section <= 1; ++c)
      {
        const vtkIdType begin = offsets[c], size = offsets[c + 1] - offsets[c];
        if (size < 3)
        {
          throw ReadError(std::string(section == 0 ? "face " : "triangle strip ") +
                          std::to_string(c) + " has only " + std::to_string(size) + " vertices");
        }
        if (section == 0)
        {
          mesh.Connectivity.insert(mesh.Connectivity.end(),
            connectivity.begin() + begin,
            connectivity.begin() + begin + size);
          mesh.Offsets.push_back(static_cast<vtkIdType>(mesh.Connectivity.size()));
          continue;
        }
        // A strip's triangles alternate their winding.
        for (vtkIdType k = 0; k + 2 < size; ++k)
        {
          const vtkIdType* p = connectivity.data() + begin + k;
          const vtkIdType triangle[3] = { k % 2 ? p[1] : p[0], k % 2 ? p[0] : p[1], p[2] };
          mesh.Connectivity.insert(mesh.Connectivity.end(), triangle, triangle + 3);
          mesh.Offsets.push_back(static_cast<vtkIdType>(mesh.Connectivity.size()));
        }
      }
      if (section >= 2)
      {
        // Lines and vertices are not surface; their indices must still be valid.
        const vtkIdType points = static_cast<vtkIdType>(mesh.Points.size() / 3);
        for (vtkIdType id : connectivity)
        {
          if (sawPoints && id >= points)
          {
            throw ReadError(keyword + ": point index " + std::to_string(id) + " out of range (" +
                            std::to_string(points) + " points)");
          }
        }
      }
    }
    else
    {
      throw ReadError(LineRef(cursor.GetLine()) + "unknown legacy VTK keyword " + Quote(tokens[0]));
    }
  }
  CheckFaces(mesh);
  return mesh;
}
}
