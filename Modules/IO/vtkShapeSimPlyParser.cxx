// PLY (ascii, binary little and big endian), parsed by ShapeSim itself:
// vtkPLYReader trusts its header's counts (allocating them up front), every
// list count and every index, and crashed or corrupted memory on list counts
// of 0, 2, 255, 10^9 or -1, on a `face` element before `vertex`, and on a file
// truncated by one byte. Here the whole structure is checked as it is read:
// each element's records must fit in the bytes that are left before any
// storage is reserved, each list count is checked against the bytes (or
// tokens) that remain, the body must end exactly where the last record ends
// (trailing whitespace aside), and the indices are checked after all elements
// are read (elements may come in any order).
#include "vtkShapeSimMeshParsing.h"

#include <cmath>
#include <limits>

namespace vtkShapeSimMeshParsing
{
namespace
{
bool TypeFromName(std::string_view name, ScalarType& type)
{
  struct Entry
  {
    const char* Name;
    ScalarType Value;
  };
  static const Entry entries[] = { { "char", ScalarType::Int8 },
    { "int8", ScalarType::Int8 },
    { "uchar", ScalarType::UInt8 },
    { "uint8", ScalarType::UInt8 },
    { "short", ScalarType::Int16 },
    { "int16", ScalarType::Int16 },
    { "ushort", ScalarType::UInt16 },
    { "uint16", ScalarType::UInt16 },
    { "int", ScalarType::Int32 },
    { "int32", ScalarType::Int32 },
    { "uint", ScalarType::UInt32 },
    { "uint32", ScalarType::UInt32 },
    { "float", ScalarType::Float32 },
    { "float32", ScalarType::Float32 },
    { "double", ScalarType::Float64 },
    { "float64", ScalarType::Float64 } };
  for (const auto& entry : entries)
  {
    if (name == entry.Name)
    {
      type = entry.Value;
      return true;
    }
  }
  return false;
}

struct Property
{
  std::string Name;
  ScalarType Value = ScalarType::Float32;
  bool IsList = false;
  ScalarType Count = ScalarType::UInt8; // lists only
};

struct Element
{
  std::string Name;
  std::uint64_t Count = 0;
  std::vector<Property> Properties;
};

enum class Format
{
  Ascii,
  BinaryLittle,
  BinaryBig
};

// Reads binary values in the file's byte order.
class BinaryCursor
{
public:
  BinaryCursor(std::string_view data, size_t position, bool bigEndian)
    : Data(data)
    , Position(position)
    , BigEndian(bigEndian)
  {
  }
  size_t Remaining() const { return this->Data.size() - this->Position; }
  size_t GetPosition() const { return this->Position; }

  // The value as a double (every PLY type fits exactly); false when the
  // bytes run out.
  bool Read(ScalarType type, double& value)
  {
    const size_t size = SizeOf(type);
    if (this->Remaining() < size)
    {
      return false;
    }
    value = static_cast<double>(
      LoadBinaryValue(this->Data.data() + this->Position, type, this->BigEndian));
    this->Position += size;
    return true;
  }
  void Skip(size_t bytes) { this->Position += bytes; }

private:
  std::string_view Data;
  size_t Position;
  bool BigEndian;
};

struct Header
{
  Format Kind = Format::Ascii;
  std::vector<Element> Elements;
  size_t BodyStart = 0;
  size_t BodyLine = 1;
};

Header ParseHeader(std::string_view data)
{
  Header header;
  if (data.substr(0, 3) != "ply" || data.size() < 4 || (data[3] != '\n' && data[3] != '\r'))
  {
    throw ReadError("not a PLY file (no 'ply' magic line)");
  }
  bool sawFormat = false;
  bool sawEnd = false;
  size_t start = 0;
  size_t number = 0;
  while (start < data.size() && !sawEnd)
  {
    size_t end = data.find('\n', start);
    if (end == std::string_view::npos)
    {
      throw ReadError(vtkErrorCode::PrematureEndOfFileError, "PLY header has no 'end_header' line");
    }
    const std::string_view line = data.substr(start, end - start);
    start = end + 1;
    ++number;
    if (number == 1)
    {
      continue; // the magic
    }
    const auto tokens = Tokens(line);
    if (tokens.empty() || tokens[0] == "comment" || tokens[0] == "obj_info")
    {
      continue; // a comment may say anything, `end_header` included
    }
    if (tokens[0] == "end_header")
    {
      sawEnd = true;
    }
    else if (tokens[0] == "format")
    {
      if (tokens.size() != 3 || sawFormat)
      {
        throw ReadError(LineRef(number) + "malformed PLY format line");
      }
      sawFormat = true;
      if (tokens[1] == "ascii")
      {
        header.Kind = Format::Ascii;
      }
      else if (tokens[1] == "binary_little_endian")
      {
        header.Kind = Format::BinaryLittle;
      }
      else if (tokens[1] == "binary_big_endian")
      {
        header.Kind = Format::BinaryBig;
      }
      else
      {
        throw ReadError(LineRef(number) + "unknown PLY format " + Quote(tokens[1]));
      }
    }
    else if (tokens[0] == "element")
    {
      long long count = 0;
      if (tokens.size() != 3 || !ParseInt(tokens[2], count) || count < 0)
      {
        throw ReadError(LineRef(number) + "malformed PLY element line");
      }
      for (const auto& element : header.Elements)
      {
        if (element.Name == tokens[1])
        {
          throw ReadError(LineRef(number) + "PLY element " + Quote(tokens[1]) + " declared twice");
        }
      }
      header.Elements.push_back({ std::string(tokens[1]), static_cast<std::uint64_t>(count), {} });
    }
    else if (tokens[0] == "property")
    {
      if (header.Elements.empty())
      {
        throw ReadError(LineRef(number) + "PLY property before any element");
      }
      Property property;
      if (tokens.size() == 5 && tokens[1] == "list")
      {
        property.IsList = true;
        if (!TypeFromName(tokens[2], property.Count) || !TypeFromName(tokens[3], property.Value))
        {
          throw ReadError(LineRef(number) + "unknown PLY property type");
        }
        if (!IsInteger(property.Count))
        {
          throw ReadError(LineRef(number) + "PLY list count type must be an integer type");
        }
        property.Name = std::string(tokens[4]);
      }
      else if (tokens.size() == 3)
      {
        if (!TypeFromName(tokens[1], property.Value))
        {
          throw ReadError(LineRef(number) + "unknown PLY property type " + Quote(tokens[1]));
        }
        property.Name = std::string(tokens[2]);
      }
      else
      {
        throw ReadError(LineRef(number) + "malformed PLY property line");
      }
      header.Elements.back().Properties.push_back(property);
    }
    else
    {
      throw ReadError(LineRef(number) + "unknown PLY header keyword " + Quote(tokens[0]));
    }
  }
  if (!sawFormat)
  {
    throw ReadError("PLY header has no 'format' line");
  }
  header.BodyStart = start;
  header.BodyLine = number + 1;
  return header;
}

// Where each wanted value of an element's records goes.
struct Roles
{
  int X = -1, Y = -1, Z = -1; // vertex
  int Indices = -1;           // face
};

Roles FindRoles(const Element& element)
{
  Roles roles;
  for (size_t p = 0; p < element.Properties.size(); ++p)
  {
    const Property& property = element.Properties[p];
    const int index = static_cast<int>(p);
    if (element.Name == "vertex" && !property.IsList)
    {
      roles.X = property.Name == "x" ? index : roles.X;
      roles.Y = property.Name == "y" ? index : roles.Y;
      roles.Z = property.Name == "z" ? index : roles.Z;
    }
    if (element.Name == "face" && property.IsList &&
        (property.Name == "vertex_indices" || property.Name == "vertex_index"))
    {
      if (!IsInteger(property.Value))
      {
        throw ReadError("PLY face indices must be of an integer type");
      }
      roles.Indices = index;
    }
  }
  return roles;
}

// The fewest bytes (binary) or tokens (ascii) one record can take: bounds the
// declared count by what the file can hold, before anything is reserved.
std::uint64_t MinimumRecordSize(const Element& element, bool binary)
{
  std::uint64_t size = 0;
  const int indices = FindRoles(element).Indices;
  for (size_t p = 0; p < element.Properties.size(); ++p)
  {
    const Property& property = element.Properties[p];
    size += binary ? SizeOf(property.IsList ? property.Count : property.Value) : 2;
    if (static_cast<int>(p) == indices)
    {
      size += 3 * (binary ? SizeOf(property.Value) : 2); // a face has at least 3
    }
  }
  return size;
}

void CheckValue(double value, const Property& property, const Element& element, std::uint64_t r)
{
  if (!std::isfinite(value))
  {
    throw ReadError("PLY " + element.Name + " " + std::to_string(r) + ": non-finite " +
                    property.Name + " (NaN or inf)");
  }
}
}

ParsedMesh ParsePly(std::string_view data)
{
  const Header header = ParseHeader(data);
  const bool binary = header.Kind != Format::Ascii;
  const std::uint64_t bodySize = data.size() - header.BodyStart;

  std::uint64_t vertices = 0, faces = 0;
  bool hasVertex = false;
  long double needed = 0;
  for (const Element& element : header.Elements)
  {
    if (element.Count > 0 && element.Properties.empty())
    {
      throw ReadError("PLY element '" + element.Name + "' has records but no properties");
    }
    needed += static_cast<long double>(element.Count) * MinimumRecordSize(element, binary);
    if (element.Name == "vertex")
    {
      hasVertex = true;
      vertices = element.Count;
      const Roles roles = FindRoles(element);
      if (roles.X < 0 || roles.Y < 0 || roles.Z < 0)
      {
        throw ReadError("PLY vertex element has no x/y/z properties");
      }
    }
    if (element.Name == "face")
    {
      faces = element.Count;
      if (element.Count > 0 && FindRoles(element).Indices < 0)
      {
        throw ReadError("PLY face element has no vertex_indices list");
      }
    }
  }
  if (!hasVertex || vertices == 0)
  {
    throw ReadError(faces ? "PLY file has faces but no vertices" : "PLY file has no vertices");
  }
  // Ascii tokens take at least two bytes (a digit and a separator), except
  // the last.
  if (needed > static_cast<long double>(bodySize) + (binary ? 0 : 1))
  {
    throw ReadError(vtkErrorCode::PrematureEndOfFileError,
      "truncated PLY: header declares " + std::to_string(vertices) + " vertices and " +
        std::to_string(faces) + " faces (at least " + CountText(needed) +
        (binary ? " bytes" : " bytes of text") + ") but the body has " + std::to_string(bodySize) +
        " bytes");
  }

  ParsedMesh mesh;
  mesh.Points.reserve(3 * vertices);
  mesh.Offsets.reserve(faces + 1);
  mesh.Connectivity.reserve(3 * faces);

  BinaryCursor bytes(data, header.BodyStart, header.Kind == Format::BinaryBig);
  TokenCursor text(data, header.BodyStart, header.BodyLine);
  for (const Element& element : header.Elements)
  {
    const Roles roles = FindRoles(element);
    const bool isVertex = element.Name == "vertex";
    const bool isFace = element.Name == "face";
    mesh.Lines += element.Name == "edge" ? static_cast<vtkIdType>(element.Count) : 0;
    for (std::uint64_t r = 0; r < element.Count; ++r)
    {
      double xyz[3] = { 0, 0, 0 };
      for (size_t p = 0; p < element.Properties.size(); ++p)
      {
        const Property& property = element.Properties[p];
        const int role = static_cast<int>(p);
        auto fail = [&](const std::string& what, unsigned long code = vtkErrorCode::FileFormatError)
        {
          const std::string at = binary ? "" : " (line " + std::to_string(text.GetLine()) + ")";
          return ReadError(
            code, "PLY " + element.Name + " " + std::to_string(r) + at + ": " + what);
        };
        auto readValue = [&](ScalarType type, double& value)
        {
          if (binary)
          {
            if (!bytes.Read(type, value))
            {
              throw fail("truncated: the file ends inside this record",
                vtkErrorCode::PrematureEndOfFileError);
            }
            return;
          }
          const std::string_view token = text.Next();
          if (token.empty())
          {
            throw fail(
              "truncated: the file ends inside this record", vtkErrorCode::PrematureEndOfFileError);
          }
          if (IsInteger(type))
          {
            long long integer = 0;
            if (!ParseInt(token, integer))
            {
              throw fail("non-integer value " + Quote(token) + " for an integer property");
            }
            value = static_cast<double>(integer);
          }
          else if (!ParseDouble(token, value))
          {
            throw fail("non-numeric value " + Quote(token));
          }
        };
        if (!property.IsList)
        {
          double value = 0;
          readValue(property.Value, value);
          if (isVertex && (role == roles.X || role == roles.Y || role == roles.Z))
          {
            CheckValue(value, property, element, r);
            xyz[role == roles.X ? 0 : role == roles.Y ? 1 : 2] = value;
          }
          continue;
        }
        double countValue = 0;
        readValue(property.Count, countValue);
        if (countValue < 0)
        {
          throw fail("negative list count " + std::to_string(ToInteger(countValue)));
        }
        const std::uint64_t count = static_cast<std::uint64_t>(countValue);
        // Bound the count by what is left before reading (or reserving) it.
        const std::uint64_t itemSize = binary ? SizeOf(property.Value) : 2;
        const std::uint64_t left = binary ? bytes.Remaining() : text.Remaining() + 1;
        if (count > left / itemSize)
        {
          throw fail("truncated: a list of " + std::to_string(count) +
                       " values runs past the end of the file",
            vtkErrorCode::PrematureEndOfFileError);
        }
        const bool wanted = isFace && role == roles.Indices;
        if (wanted && count < 3)
        {
          throw fail("face with " + std::to_string(count) + " vertices (at least 3 needed)");
        }
        for (std::uint64_t k = 0; k < count; ++k)
        {
          double value = 0;
          readValue(property.Value, value);
          if (wanted)
          {
            if (value < 0 || value >= static_cast<double>(vertices))
            {
              throw fail("vertex index " + std::to_string(ToInteger(value)) + " out of range (" +
                         std::to_string(vertices) + " vertices)");
            }
            mesh.Connectivity.push_back(static_cast<vtkIdType>(value));
          }
        }
        if (wanted)
        {
          mesh.Offsets.push_back(static_cast<vtkIdType>(mesh.Connectivity.size()));
        }
      }
      if (isVertex)
      {
        mesh.Points.insert(mesh.Points.end(), xyz, xyz + 3);
      }
    }
  }
  // The body must end where the last record ends.
  if (binary)
  {
    for (size_t i = bytes.GetPosition(); i < data.size(); ++i)
    {
      if (!IsSpace(data[i]) && data[i] != '\0')
      {
        throw ReadError("PLY body has " + std::to_string(data.size() - bytes.GetPosition()) +
                        " bytes after the last record the header declares");
      }
    }
  }
  else if (!text.AtEnd())
  {
    throw ReadError(LineRef(text.GetLine()) + "PLY body has more values than the header declares");
  }
  return mesh;
}
}
