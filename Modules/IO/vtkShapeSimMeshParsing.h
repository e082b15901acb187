// What ShapeSim's own mesh parsers share (private to the IO module): the
// parsed mesh, the one exception they throw for a defect of the file, and
// strict number and token helpers.
//
// Every parser works on the whole file in memory and trusts nothing it reads:
// a count, a size or an index is checked against what the remaining bytes can
// hold before anything is allocated, so memory stays a small multiple of the
// file size whatever the header claims.
#ifndef vtkShapeSimMeshParsing_h
#define vtkShapeSimMeshParsing_h

#include "vtkErrorCode.h"
#include "vtkType.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace vtkShapeSimMeshParsing
{
// A defect of the file; becomes the reader's one-line error message and its
// error code: one of VTK's (vtkErrorCode: FileFormatError unless said) or
// vtkShapeSimErrorCode::BadInput for a geometric defect of a well-formed file.
struct ReadError : std::runtime_error
{
  explicit ReadError(const std::string& defect)
    : ReadError(vtkErrorCode::FileFormatError, defect)
  {
  }
  ReadError(unsigned long code, const std::string& defect)
    : std::runtime_error(defect)
    , Code(code)
  {
  }
  unsigned long Code;
};

// Faces as offsets into a connectivity list (vtkCellArray's own layout), so
// the reader hands them to VTK without another copy.
struct ParsedMesh
{
  std::vector<double> Points; // x y z per point
  std::vector<vtkIdType> Offsets{ 0 };
  std::vector<vtkIdType> Connectivity;
  vtkIdType Lines = 0; // line cells (edges) seen, for the "wireframe" message

  vtkIdType GetNumberOfPoints() const { return static_cast<vtkIdType>(this->Points.size() / 3); }
  vtkIdType GetNumberOfFaces() const { return static_cast<vtkIdType>(this->Offsets.size() - 1); }
};

// Own parsers, one per format (one file each). Each throws ReadError with the
// defect (no file name) and checks face sizes (>= 3) and that every index is
// in range.
ParsedMesh ParsePly(std::string_view data);
ParsedMesh ParseLegacyVtk(std::string_view data);
ParsedMesh ParseOff(std::string_view data);
ParsedMesh ParseVtp(std::string_view data);

// Binary scalars as the formats store them (PLY, legacy VTK, VTP, binary
// OFF); each format maps its own type names onto these.
enum class ScalarType
{
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Int64,
  UInt64,
  Float32,
  Float64
};

inline size_t SizeOf(ScalarType type)
{
  switch (type)
  {
    case ScalarType::Int8:
    case ScalarType::UInt8:
      return 1;
    case ScalarType::Int16:
    case ScalarType::UInt16:
      return 2;
    case ScalarType::Int32:
    case ScalarType::UInt32:
    case ScalarType::Float32:
      return 4;
    case ScalarType::Int64:
    case ScalarType::UInt64:
    case ScalarType::Float64:
      return 8;
  }
  return 1;
}

inline bool IsInteger(ScalarType type)
{
  return type != ScalarType::Float32 && type != ScalarType::Float64;
}

inline bool IsBigEndianHost()
{
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

// One T from unaligned bytes in the given byte order.
template<typename T>
T LoadBinary(const char* bytes, bool bigEndian)
{
  unsigned char copy[sizeof(T)];
  std::memcpy(copy, bytes, sizeof(T));
  if (bigEndian != IsBigEndianHost())
  {
    std::reverse(copy, copy + sizeof(T));
  }
  T value;
  std::memcpy(&value, copy, sizeof(T));
  return value;
}

// Calls visit(i, value) for `count` consecutive values of `type` at `bytes`
// (the caller has checked that count x SizeOf(type) bytes are there). Values
// come as long double, which holds every 64-bit integer exactly; the switch is
// outside the loop.
template<typename Visit>
void ForEachBinaryValue(const char* bytes,
  size_t count,
  ScalarType type,
  bool bigEndian,
  Visit&& visit)
{
  auto each = [&](auto zero)
  {
    using T = decltype(zero);
    for (size_t i = 0; i < count; ++i, bytes += sizeof(T))
    {
      visit(i, static_cast<long double>(LoadBinary<T>(bytes, bigEndian)));
    }
  };
  switch (type)
  {
    case ScalarType::Int8:
      each(std::int8_t{});
      break;
    case ScalarType::UInt8:
      each(std::uint8_t{});
      break;
    case ScalarType::Int16:
      each(std::int16_t{});
      break;
    case ScalarType::UInt16:
      each(std::uint16_t{});
      break;
    case ScalarType::Int32:
      each(std::int32_t{});
      break;
    case ScalarType::UInt32:
      each(std::uint32_t{});
      break;
    case ScalarType::Int64:
      each(std::int64_t{});
      break;
    case ScalarType::UInt64:
      each(std::uint64_t{});
      break;
    case ScalarType::Float32:
      each(float{});
      break;
    case ScalarType::Float64:
      each(double{});
      break;
  }
}

// One value of `type` at `bytes`.
inline long double LoadBinaryValue(const char* bytes, ScalarType type, bool bigEndian)
{
  long double value = 0;
  ForEachBinaryValue(bytes, 1, type, bigEndian, [&](size_t, long double v) { value = v; });
  return value;
}

// Strict number parsing: the whole token must be a number (a leading '+' is
// allowed, as in C's strtod).
inline bool ParseDouble(std::string_view token, double& value)
{
  if (!token.empty() && token.front() == '+')
  {
    token.remove_prefix(1);
  }
  const char* end = token.data() + token.size();
  auto result = std::from_chars(token.data(), end, value);
  return !token.empty() && result.ec == std::errc() && result.ptr == end;
}

inline bool ParseInt(std::string_view token, long long& value)
{
  if (!token.empty() && token.front() == '+')
  {
    token.remove_prefix(1);
  }
  const char* end = token.data() + token.size();
  auto result = std::from_chars(token.data(), end, value);
  return !token.empty() && result.ec == std::errc() && result.ptr == end;
}

inline bool IsSpace(char c)
{
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

// Whitespace-separated tokens of one line.
inline std::vector<std::string_view> Tokens(std::string_view line)
{
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size())
  {
    while (i < line.size() && IsSpace(line[i]))
    {
      ++i;
    }
    size_t j = i;
    while (j < line.size() && !IsSpace(line[j]))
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

// A cursor over a text body: whitespace-separated tokens across lines, with
// the line number kept for messages.
class TokenCursor
{
public:
  TokenCursor(std::string_view data, size_t position, size_t line)
    : Data(data)
    , Position(position)
    , Line(line)
  {
  }
  // The next token, or an empty view at the end of the data.
  std::string_view Next()
  {
    this->SkipSpace();
    const size_t start = this->Position;
    while (this->Position < this->Data.size() && !IsSpace(this->Data[this->Position]))
    {
      ++this->Position;
    }
    return this->Data.substr(start, this->Position - start);
  }
  bool AtEnd()
  {
    this->SkipSpace();
    return this->Position >= this->Data.size();
  }
  size_t GetLine() const { return this->Line; }
  size_t GetPosition() const { return this->Position; }
  // Bytes not yet read: an upper bound on how many tokens can follow (x2).
  size_t Remaining() const { return this->Data.size() - this->Position; }

private:
  void SkipSpace()
  {
    while (this->Position < this->Data.size() && IsSpace(this->Data[this->Position]))
    {
      this->Line += this->Data[this->Position] == '\n';
      ++this->Position;
    }
  }
  std::string_view Data;
  size_t Position;
  size_t Line;
};

inline std::string LineRef(size_t line)
{
  return "line " + std::to_string(line) + ": ";
}

// Quotes a token for a message, cut short and with control bytes escaped, so a
// hostile file cannot put a newline or a megabyte into the one-line error.
inline std::string Quote(std::string_view token)
{
  std::string text = "'";
  for (size_t i = 0; i < token.size() && i < 40; ++i)
  {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c < 32 || c >= 127)
    {
      static const char* hex = "0123456789abcdef";
      text += "\\x";
      text += hex[c >> 4];
      text += hex[c & 15];
    }
    else
    {
      text += static_cast<char>(c);
    }
  }
  if (token.size() > 40)
  {
    text += "...";
  }
  return text + "'";
}

// A value read as a double, as an integer for a message or a comparison:
// clamped, since converting a double beyond long long's range is undefined.
inline long long ToInteger(double value)
{
  if (!(value == value))
  {
    return 0;
  }
  if (value >= 9.2e18)
  {
    return 9200000000000000000LL;
  }
  if (value <= -9.2e18)
  {
    return -9200000000000000000LL;
  }
  return static_cast<long long>(value);
}

// Any value (a count, or an index read from a hostile file) for a message.
inline std::string CountText(long double value)
{
  if (value < 0)
  {
    return "-" + CountText(-value);
  }
  return value < 1e18L ? std::to_string(static_cast<unsigned long long>(value))
                       : std::to_string(static_cast<double>(value));
}

// Checks that every face has >= 3 vertices and every index is in range.
void CheckFaces(const ParsedMesh& mesh);
}

#endif
