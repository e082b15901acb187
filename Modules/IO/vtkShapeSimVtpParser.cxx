// VTK XML PolyData (.vtp), parsed by ShapeSim itself on expat (VTK's XML
// parser library) and VTK's decompressors. vtkXMLPolyDataReader allocates
// every declared count, size header and compressed-block table before it
// checks them against the file (1.4-4.4 GB for files of a few hundred bytes),
// skips invalid base64 characters (16 of 42 points read, exit 0), reads the
// ascii token `1..0` as two numbers and spent minutes on a NumberOfComponents
// of 10^90: a fuzzing campaign found a new such case every few minutes. Here
// nothing is allocated before it is known to fit: every array's size follows
// from the piece's counts, and its encoded bytes must hold exactly that much
// (uncompressed) or decompress, block by block, into exactly that much, at no
// more than kMaxCompressionRatio to one. Only what the method needs is
// decoded: the points, the polygons and the triangle strips (as triangles);
// point and cell data are skipped unread.
#include "vtkShapeSimMeshParsing.h"

#include "vtkDataCompressor.h"
#include "vtkLZ4DataCompressor.h"
#include "vtkLZMADataCompressor.h"
#include "vtkSmartPointer.h"
#include "vtkZLibDataCompressor.h"
#include "vtk_expat.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>

namespace vtkShapeSimMeshParsing
{
namespace
{
// A real mesh's coordinates and indices compress 2-10 to one; zlib's and
// LZ4's formats cannot exceed ~1032 and ~255 to one, LZMA's ~7000. A block
// that claims more is a decompression bomb, refused before it is inflated.
constexpr double kMaxCompressionRatio = 256.0;

struct XmlElement
{
  std::string Name;
  std::vector<std::pair<std::string, std::string>> Attributes;
  std::string Text; // character data directly inside (DataArray only)
  std::vector<size_t> Children;
  long Line = 0;

  const std::string* Find(std::string_view name) const
  {
    for (const auto& attribute : this->Attributes)
    {
      if (attribute.first == name)
      {
        return &attribute.second;
      }
    }
    return nullptr;
  }
  std::string_view Get(std::string_view name) const
  {
    const std::string* value = this->Find(name);
    return value ? std::string_view(*value) : std::string_view();
  }
};

struct XmlDocument
{
  std::vector<XmlElement> Elements;         // [0] is the root once parsed
  std::vector<size_t> Open;                 // the elements not yet closed
  size_t AppendedStart = std::string::npos; // first byte after '_'
  std::string Error;
  XML_Parser Parser = nullptr;
  std::string_view Data;

  const XmlElement* Child(const XmlElement& parent, std::string_view name) const
  {
    for (size_t child : parent.Children)
    {
      if (this->Elements[child].Name == name)
      {
        return &this->Elements[child];
      }
    }
    return nullptr;
  }
};

void Fail(XmlDocument& document, std::string message)
{
  if (document.Error.empty())
  {
    document.Error = std::move(message);
  }
  XML_StopParser(document.Parser, XML_FALSE);
}

constexpr size_t kIgnored = std::numeric_limits<size_t>::max();

// Only the elements on the way to the points and cells are kept (a file of
// a million unrelated elements costs no more than their bytes).
bool IsKept(std::string_view parent, std::string_view name)
{
  return (parent == "VTKFile" && (name == "PolyData" || name == "AppendedData")) ||
         (parent == "PolyData" && name == "Piece") ||
         (parent == "Piece" && (name == "Points" || name == "Verts" || name == "Lines" ||
                                 name == "Polys" || name == "Strips")) ||
         ((parent == "Points" || parent == "Verts" || parent == "Lines" || parent == "Polys" ||
            parent == "Strips") &&
           name == "DataArray");
}

void XMLCALL StartElement(void* user, const XML_Char* name, const XML_Char** attributes)
{
  auto& document = *static_cast<XmlDocument*>(user);
  const size_t parent = document.Open.empty() ? kIgnored : document.Open.back();
  if (!document.Open.empty() &&
      (parent == kIgnored || !IsKept(document.Elements[parent].Name, name)))
  {
    document.Open.push_back(kIgnored);
    return;
  }
  XmlElement element;
  element.Name = name;
  element.Line = static_cast<long>(XML_GetCurrentLineNumber(document.Parser));
  for (const XML_Char** a = attributes; a[0] && a[1]; a += 2)
  {
    element.Attributes.emplace_back(a[0], a[1]);
  }
  const size_t index = document.Elements.size();
  if (parent != kIgnored)
  {
    document.Elements[parent].Children.push_back(index);
  }
  document.Elements.push_back(std::move(element));
  document.Open.push_back(index);
  if (document.Elements[index].Name == "AppendedData")
  {
    // The raw bytes that follow are not XML: stop here, as VTK does, and
    // find the '_' that starts them.
    if (document.Open.size() != 2 || document.Elements[0].Name != "VTKFile")
    {
      Fail(document, "AppendedData is not a child of VTKFile");
      return;
    }
    const XML_Index tagStart = XML_GetCurrentByteIndex(document.Parser);
    const int tagBytes = XML_GetCurrentByteCount(document.Parser);
    if (tagStart < 0 || tagBytes <= 0)
    {
      Fail(document, "cannot locate the AppendedData element");
      return;
    }
    const size_t underscore =
      document.Data.find('_', static_cast<size_t>(tagStart) + static_cast<size_t>(tagBytes));
    if (underscore == std::string_view::npos)
    {
      Fail(document, "AppendedData has no '_' before its data");
      return;
    }
    for (size_t k = static_cast<size_t>(tagStart) + tagBytes; k < underscore; ++k)
    {
      if (!IsSpace(document.Data[k]))
      {
        Fail(document, "unexpected text before the '_' of AppendedData");
        return;
      }
    }
    document.AppendedStart = underscore + 1;
    XML_StopParser(document.Parser, XML_FALSE);
  }
}

void XMLCALL EndElement(void* user, const XML_Char*)
{
  auto& document = *static_cast<XmlDocument*>(user);
  if (!document.Open.empty())
  {
    document.Open.pop_back();
  }
}

void XMLCALL CharacterData(void* user, const XML_Char* text, int length)
{
  auto& document = *static_cast<XmlDocument*>(user);
  if (!document.Open.empty() && document.Open.back() != kIgnored)
  {
    XmlElement& element = document.Elements[document.Open.back()];
    if (element.Name == "DataArray")
    {
      element.Text.append(text, static_cast<size_t>(length));
    }
  }
}

// Entities are how a few bytes of XML expand into gigabytes; VTK never
// writes a document type.
void XMLCALL StartDoctype(void* user, const XML_Char*, const XML_Char*, const XML_Char*, int)
{
  Fail(*static_cast<XmlDocument*>(user),
    "XML document type or entity declarations are not allowed in a .vtp file");
}

XmlDocument ParseXml(std::string_view data)
{
  XmlDocument document;
  document.Data = data;
  std::unique_ptr<std::remove_pointer_t<XML_Parser>, decltype(&XML_ParserFree)> parser(
    XML_ParserCreate(nullptr), &XML_ParserFree);
  if (!parser)
  {
    throw ReadError("cannot create an XML parser");
  }
  document.Parser = parser.get();
  XML_SetUserData(parser.get(), &document);
  XML_SetElementHandler(parser.get(), &StartElement, &EndElement);
  XML_SetCharacterDataHandler(parser.get(), &CharacterData);
  XML_SetStartDoctypeDeclHandler(parser.get(), &StartDoctype);
  // Expat takes an int length: feed the file in pieces.
  constexpr size_t piece = 1 << 20;
  for (size_t at = 0; at < data.size() || at == 0; at += piece)
  {
    const size_t length = std::min(piece, data.size() - at);
    const bool last = at + length >= data.size();
    if (XML_Parse(parser.get(), data.data() + at, static_cast<int>(length), last) != XML_STATUS_OK)
    {
      if (!document.Error.empty())
      {
        throw ReadError(document.Error);
      }
      if (document.AppendedStart != std::string::npos)
      {
        break; // stopped at AppendedData on purpose
      }
      throw ReadError("XML error at line " +
                      std::to_string(XML_GetCurrentLineNumber(parser.get())) + ": " +
                      XML_ErrorString(XML_GetErrorCode(parser.get())));
    }
    if (last)
    {
      break;
    }
  }
  if (document.Elements.empty())
  {
    throw ReadError("not a VTK XML file (no element)");
  }
  return document;
}

// ------------------------------------------------------------------ arrays
bool ScalarFromName(std::string_view name, ScalarType& scalar)
{
  static const struct
  {
    const char* Name;
    ScalarType Value;
  } entries[] = { { "Int8", ScalarType::Int8 },
    { "UInt8", ScalarType::UInt8 },
    { "Int16", ScalarType::Int16 },
    { "UInt16", ScalarType::UInt16 },
    { "Int32", ScalarType::Int32 },
    { "UInt32", ScalarType::UInt32 },
    { "Int64", ScalarType::Int64 },
    { "UInt64", ScalarType::UInt64 },
    { "Float32", ScalarType::Float32 },
    { "Float64", ScalarType::Float64 } };
  for (const auto& entry : entries)
  {
    if (name == entry.Name)
    {
      scalar = entry.Value;
      return true;
    }
  }
  return false;
}

struct Layout
{
  bool LittleEndian = true;
  size_t HeaderBytes = 4; // UInt32 or UInt64 size headers
  std::string Compressor; // empty: none
  std::string_view Data;
  size_t AppendedStart = std::string::npos;
  bool AppendedBase64 = false;
  // Bytes of the appended section the arrays read so far: each byte belongs
  // to one array, so arrays that overlap (many pieces pointing at one
  // offset, multiplying the work) are refused.
  size_t AppendedRead = 0;
};

// Strict base64: the alphabet only, '=' only as the padding of a quad; a
// text may hold several separately padded runs (VTK encodes an array's size
// header and its data apart). Works on a view of the text: many arrays may
// start in one appended section.
class Base64Reader
{
public:
  // Inline arrays may spread their text over lines (whitespace skipped, any
  // other character an error); appended data is one unbroken run.
  Base64Reader(std::string_view text, bool inline_, const std::string& what)
    : Text(text)
    , Inline(inline_)
    , What(what)
  {
    if (this->Inline)
    {
      for (size_t i = 0; i < text.size(); ++i)
      {
        if (IsSpace(text[i]))
        {
          continue;
        }
        if (!IsBase64(text[i]))
        {
          throw ReadError(what + ": invalid base64 character " + Quote(text.substr(i, 1)) +
                          " at byte " + std::to_string(i));
        }
        ++this->Characters;
      }
    }
    else
    {
      this->Characters = text.size();
    }
  }
  // Decodes the next `bytes` bytes. The text is one stream of quads, a
  // padded quad ("xy==", "xyz=") giving fewer bytes wherever it is: VTK's
  // writer pads the size header apart from the data, other writers do not.
  std::string Read(size_t bytes)
  {
    if (bytes > this->BytesLeft())
    {
      throw this->Truncated(bytes);
    }
    std::string out = std::move(this->Pending);
    this->Pending.clear();
    size_t written = out.size();
    out.resize(bytes + 2);
    static const std::array<signed char, 256> table = Base64Table();
    while (written < bytes)
    {
      unsigned char c[4];
      for (unsigned char& k : c)
      {
        while (
          this->Inline && this->Position < this->Text.size() && IsSpace(this->Text[this->Position]))
        {
          ++this->Position;
        }
        if (this->Used >= this->Characters || this->Position >= this->Text.size() ||
            (table[static_cast<unsigned char>(this->Text[this->Position])] < 0 &&
              this->Text[this->Position] != '='))
        {
          throw this->Truncated(bytes - written);
        }
        k = static_cast<unsigned char>(this->Text[this->Position++]);
        ++this->Used;
      }
      // "xy==" holds one byte, "xyz=" two; '=' anywhere else is malformed.
      const int pad = c[3] != '=' ? 0 : c[2] != '=' ? 1 : 2;
      const int v0 = table[c[0]], v1 = table[c[1]];
      const int v2 = pad == 2 ? 0 : table[c[2]], v3 = pad ? 0 : table[c[3]];
      if ((v0 | v1 | v2 | v3) < 0)
      {
        throw ReadError(
          this->What + ": malformed base64 padding at character " + std::to_string(this->Used - 4));
      }
      const unsigned triple = (static_cast<unsigned>(v0) << 18) |
                              (static_cast<unsigned>(v1) << 12) | (static_cast<unsigned>(v2) << 6) |
                              static_cast<unsigned>(v3);
      out[written] = static_cast<char>(triple >> 16);
      out[written + 1] = static_cast<char>((triple >> 8) & 0xFF);
      out[written + 2] = static_cast<char>(triple & 0xFF);
      written += static_cast<size_t>(3 - pad);
    }
    out.resize(written);
    this->Pending = out.substr(bytes);
    out.resize(bytes);
    return out;
  }
  size_t BytesLeft() const
  {
    return (this->Characters - this->Used) / 4 * 3 + this->Pending.size();
  }
  size_t Consumed() const { return this->Position; }
  bool AtEnd() const { return this->Used == this->Characters && this->Pending.empty(); }

private:
  static int Base64Value(char c)
  {
    if (c >= 'A' && c <= 'Z')
    {
      return c - 'A';
    }
    if (c >= 'a' && c <= 'z')
    {
      return c - 'a' + 26;
    }
    if (c >= '0' && c <= '9')
    {
      return c - '0' + 52;
    }
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  }
  static bool IsBase64(char c) { return c == '=' || Base64Value(c) >= 0; }
  static std::array<signed char, 256> Base64Table()
  {
    std::array<signed char, 256> table{};
    for (int c = 0; c < 256; ++c)
    {
      table[c] = static_cast<signed char>(Base64Value(static_cast<char>(c)));
    }
    return table;
  }
  ReadError Truncated(size_t bytes) const
  {
    return ReadError(vtkErrorCode::PrematureEndOfFileError,
      this->What + ": base64 data ends after " + std::to_string(this->Used) + " characters, " +
        std::to_string(bytes) + " more bytes expected");
  }
  std::string_view Text;
  bool Inline;
  std::string What;
  size_t Characters = 0; // base64 characters in the text (an upper bound when appended)
  size_t Used = 0;       // of those, read
  size_t Position = 0;   // in the text, spaces included
  std::string Pending;   // bytes of the last quad not yet read
};

// The encoded bytes of one binary or appended array: its size header and
// its payload, read in that order.
class ArrayBytes
{
public:
  virtual ~ArrayBytes() = default;
  virtual std::string Read(size_t bytes) = 0;
  // The next `bytes` bytes without a copy where the file holds them as they
  // are (raw appended data); else decoded into `storage`.
  virtual std::string_view View(size_t bytes, std::string& storage)
  {
    storage = this->Read(bytes);
    return storage;
  }
  virtual size_t BytesLeft() const = 0;
  virtual size_t Consumed() const = 0; // bytes (or characters) of the file read
  virtual bool AtEnd() const = 0;
};

class RawBytes : public ArrayBytes
{
public:
  RawBytes(std::string_view data, const std::string& what)
    : Data(data)
    , What(what)
  {
  }
  std::string Read(size_t bytes) override
  {
    if (bytes > this->Data.size() - this->Position)
    {
      throw ReadError(vtkErrorCode::PrematureEndOfFileError,
        this->What + ": appended data ends " + std::to_string(this->Data.size() - this->Position) +
          " bytes into the array, " + std::to_string(bytes) + " more expected");
    }
    std::string out(this->Data.substr(this->Position, bytes));
    this->Position += bytes;
    return out;
  }
  std::string_view View(size_t bytes, std::string&) override
  {
    if (bytes > this->Data.size() - this->Position)
    {
      this->Read(bytes); // throws with the message
    }
    const std::string_view out = this->Data.substr(this->Position, bytes);
    this->Position += bytes;
    return out;
  }
  size_t BytesLeft() const override { return this->Data.size() - this->Position; }
  size_t Consumed() const override { return this->Position; }
  bool AtEnd() const override { return this->Position == this->Data.size(); }

private:
  std::string_view Data;
  std::string What;
  size_t Position = 0;
};

class EncodedBytes : public ArrayBytes
{
public:
  EncodedBytes(std::string_view text, bool skipSpace, const std::string& what)
    : Reader(text, skipSpace, what)
  {
  }
  std::string Read(size_t bytes) override { return this->Reader.Read(bytes); }
  size_t BytesLeft() const override { return this->Reader.BytesLeft(); }
  size_t Consumed() const override { return this->Reader.Consumed(); }
  bool AtEnd() const override { return this->Reader.AtEnd(); }

private:
  Base64Reader Reader;
};

std::uint64_t HeaderValue(const std::string& bytes, size_t index, const Layout& layout)
{
  std::uint64_t value = 0;
  const size_t h = layout.HeaderBytes;
  for (size_t k = 0; k < h; ++k)
  {
    const size_t at = index * h + (layout.LittleEndian ? h - 1 - k : k);
    value = (value << 8) | static_cast<unsigned char>(bytes[at]);
  }
  return value;
}

vtkSmartPointer<vtkDataCompressor> NewCompressor(const std::string& name)
{
  if (name == "vtkZLibDataCompressor")
  {
    return vtkSmartPointer<vtkZLibDataCompressor>::New();
  }
  if (name == "vtkLZ4DataCompressor")
  {
    return vtkSmartPointer<vtkLZ4DataCompressor>::New();
  }
  return vtkSmartPointer<vtkLZMADataCompressor>::New();
}

// The payload of a binary or appended array, exactly `expected` bytes.
std::string_view ReadPayload(ArrayBytes& bytes,
  size_t expected,
  const Layout& layout,
  const std::string& what,
  std::string& storage)
{
  const size_t h = layout.HeaderBytes;
  if (layout.Compressor.empty())
  {
    const std::uint64_t size = HeaderValue(bytes.Read(h), 0, layout);
    if (size != expected)
    {
      throw ReadError(what + " declares " + std::to_string(size) + " bytes where its counts need " +
                      std::to_string(expected));
    }
    return bytes.View(expected, storage);
  }
  // Compressed: block count, block size, last block's size, then each
  // block's compressed size; all of it read as one run.
  const std::string head = bytes.Read(3 * h);
  const std::uint64_t blocks = HeaderValue(head, 0, layout);
  const std::uint64_t blockSize = HeaderValue(head, 1, layout);
  const std::uint64_t lastSize =
    HeaderValue(head, 2, layout) ? HeaderValue(head, 2, layout) : blockSize;
  const long double total =
    blocks == 0 ? 0.0L : static_cast<long double>(blocks - 1) * blockSize + lastSize;
  if (total != static_cast<long double>(expected) || lastSize > blockSize)
  {
    throw ReadError(what + " declares " + std::to_string(blocks) + " compressed blocks of " +
                    std::to_string(blockSize) + " bytes (" + CountText(total) +
                    " in all) where its counts need " + std::to_string(expected));
  }
  if (blocks > bytes.BytesLeft() / h)
  {
    throw ReadError(what + " declares " + std::to_string(blocks) +
                    " compressed blocks, more than the file can hold");
  }
  // The block sizes continue the run of the first three values.
  const std::string header = head + bytes.Read(static_cast<size_t>(blocks) * h);
  std::vector<std::uint64_t> compressedSizes(static_cast<size_t>(blocks));
  long double compressedTotal = 0;
  for (size_t b = 0; b < compressedSizes.size(); ++b)
  {
    compressedSizes[b] = HeaderValue(header, 3 + b, layout);
    compressedTotal += compressedSizes[b];
    const std::uint64_t plain = b + 1 == compressedSizes.size() ? lastSize : blockSize;
    if (static_cast<long double>(plain) >
        kMaxCompressionRatio * static_cast<long double>(compressedSizes[b]) + 64.0L)
    {
      throw ReadError(what + ": block " + std::to_string(b) + " would expand " +
                      std::to_string(compressedSizes[b]) + " bytes to " + std::to_string(plain) +
                      " (more than " + std::to_string(static_cast<int>(kMaxCompressionRatio)) +
                      " to one)");
    }
  }
  if (compressedTotal > static_cast<long double>(bytes.BytesLeft()))
  {
    throw ReadError(what + " declares " + CountText(compressedTotal) +
                    " bytes of compressed blocks but holds only " +
                    std::to_string(bytes.BytesLeft()));
  }
  const std::string packed = bytes.Read(static_cast<size_t>(compressedTotal));
  auto compressor = NewCompressor(layout.Compressor);
  std::string& out = storage;
  out.assign(expected, '\0');
  size_t from = 0, to = 0;
  for (size_t b = 0; b < compressedSizes.size(); ++b)
  {
    const size_t plain =
      static_cast<size_t>(b + 1 == compressedSizes.size() ? lastSize : blockSize);
    const size_t got = plain == 0 ? 0
                                  : compressor->Uncompress(
                                      reinterpret_cast<const unsigned char*>(packed.data()) + from,
                                      static_cast<size_t>(compressedSizes[b]),
                                      reinterpret_cast<unsigned char*>(&out[to]),
                                      plain);
    if (got != plain)
    {
      throw ReadError(what + ": compressed block " + std::to_string(b) + " is corrupt");
    }
    from += static_cast<size_t>(compressedSizes[b]);
    to += plain;
  }
  return out;
}

// Decodes `count` values of a DataArray, handing each to `store` in order.
template<typename Store>
void DecodeArray(const XmlElement& array,
  size_t count,
  Layout& layout,
  const std::string& what,
  bool integers,
  Store&& store)
{
  ScalarType scalar;
  const std::string_view type = array.Get("type");
  if (!ScalarFromName(type, scalar))
  {
    throw ReadError(what + ": unsupported data type " + Quote(type));
  }
  const bool isFloat = !IsInteger(scalar);
  const size_t size = SizeOf(scalar);
  if (integers && isFloat)
  {
    throw ReadError(what + ": indices must be integers, not " + Quote(type));
  }
  const std::string_view format = array.Get("format");
  if (format == "ascii")
  {
    if (count > array.Text.size() / 2 + 1)
    {
      throw ReadError(what + " holds at most " + std::to_string(array.Text.size() / 2 + 1) +
                      " values, " + std::to_string(count) + " expected");
    }
    TokenCursor tokens(array.Text, 0, 0);
    for (size_t i = 0; i < count; ++i)
    {
      const std::string_view token = tokens.Next();
      if (token.empty())
      {
        throw ReadError(
          what + " holds " + std::to_string(i) + " values, " + std::to_string(count) + " expected");
      }
      long double value = 0;
      double real = 0;
      long long integer = 0;
      if (isFloat ? !ParseDouble(token, real) : !ParseInt(token, integer))
      {
        throw ReadError(what + ": non-numeric value " + Quote(token));
      }
      value = isFloat ? real : static_cast<long double>(integer);
      store(i, value);
    }
    if (!tokens.AtEnd())
    {
      throw ReadError(what + " holds more than the " + std::to_string(count) + " values expected");
    }
    return;
  }
  if (count > std::numeric_limits<size_t>::max() / 16)
  {
    throw ReadError(what + ": count out of range");
  }
  const size_t expected = count * size;
  std::unique_ptr<ArrayBytes> bytes;
  if (format == "binary")
  {
    bytes = std::make_unique<EncodedBytes>(array.Text, true, what);
  }
  else if (format == "appended")
  {
    long long offset = -1;
    const std::string_view text = array.Get("offset");
    if (layout.AppendedStart == std::string::npos || !ParseInt(text, offset) || offset < 0 ||
        static_cast<unsigned long long>(offset) > layout.Data.size() - layout.AppendedStart)
    {
      throw ReadError(
        what + ": appended data offset " + Quote(text) + " missing or past the end of the file");
    }
    const std::string_view rest = layout.Data.substr(layout.AppendedStart + offset);
    if (layout.AppendedBase64)
    {
      bytes = std::make_unique<EncodedBytes>(rest, false, what);
    }
    else
    {
      bytes = std::make_unique<RawBytes>(rest, what);
    }
  }
  else
  {
    throw ReadError(what + ": unknown format " + Quote(format));
  }
  // Nothing the size of the payload is allocated before the bytes it comes
  // from are known to be there (or to expand at a credible ratio).
  const long double reachable = layout.Compressor.empty()
                                  ? static_cast<long double>(bytes->BytesLeft())
                                  : kMaxCompressionRatio * bytes->BytesLeft() + 64.0L;
  if (static_cast<long double>(expected) > reachable)
  {
    throw ReadError(what + " needs " + std::to_string(expected) + " bytes for " +
                    std::to_string(count) + " values but holds at most " + CountText(reachable));
  }
  std::string storage;
  const std::string_view payload = ReadPayload(*bytes, expected, layout, what, storage);
  if (format == "binary" && !bytes->AtEnd())
  {
    throw ReadError(what + " holds more data than its counts need");
  }
  if (format == "appended")
  {
    layout.AppendedRead += bytes->Consumed();
    if (layout.AppendedRead > layout.Data.size() - layout.AppendedStart)
    {
      throw ReadError(what + ": appended arrays overlap (more read than the section holds)");
    }
  }
  ForEachBinaryValue(payload.data(), count, scalar, !layout.LittleEndian, store);
}

long long CountAttribute(const XmlElement& piece,
  const char* name,
  long double limit,
  size_t fileSize)
{
  const std::string* text = piece.Find(name);
  long long value = 0;
  if (text && (!ParseInt(*text, value) || value < 0))
  {
    throw ReadError(std::string("Piece: malformed ") + name + " " + Quote(*text));
  }
  if (static_cast<long double>(value) > limit)
  {
    throw ReadError(std::string("declared ") + name + " count " + std::to_string(value) +
                    " is more than the file's " + std::to_string(fileSize) +
                    " bytes can hold (even compressed " +
                    std::to_string(static_cast<int>(kMaxCompressionRatio)) + " to one)");
  }
  return value;
}

const XmlElement& NamedArray(const XmlDocument& document,
  const XmlElement& section,
  std::string_view name,
  const std::string& what)
{
  for (size_t child : section.Children)
  {
    const XmlElement& element = document.Elements[child];
    if (element.Name == "DataArray" && element.Get("Name") == name)
    {
      return element;
    }
  }
  throw ReadError(what + " has no '" + std::string(name) + "' array");
}

// A cell section's (Polys or Strips) offsets and connectivity, checked:
// offsets rise from 0 to the connectivity's length, indices lie in the piece.
void ReadCells(const XmlDocument& document,
  const XmlElement* section,
  long long cells,
  long long piecePoints,
  Layout& layout,
  const std::string& what,
  std::vector<vtkIdType>& offsets,
  std::vector<vtkIdType>& connectivity)
{
  offsets.assign(1, 0);
  connectivity.clear();
  if (cells == 0 && !section)
  {
    return;
  }
  if (!section)
  {
    throw ReadError("the piece declares " + std::to_string(cells) + " " + what + " but has no " +
                    what + " element");
  }
  const XmlElement& offsetArray = NamedArray(document, *section, "offsets", what);
  const XmlElement& connectivityArray = NamedArray(document, *section, "connectivity", what);
  DecodeArray(offsetArray,
    static_cast<size_t>(cells),
    layout,
    what + " offsets",
    true,
    [&](size_t i, long double value)
    {
      if (value > 9.0e15L)
      {
        throw ReadError(what + " offsets: value " + CountText(value) + " at cell " +
                        std::to_string(i) + " out of range");
      }
      if (value < offsets.back())
      {
        throw ReadError(what + " offsets: value " + std::to_string(static_cast<long long>(value)) +
                        " at cell " + std::to_string(i) + " is below the one before it");
      }
      if (i == 0)
      {
        offsets.reserve(static_cast<size_t>(cells) + 1);
      }
      offsets.push_back(static_cast<vtkIdType>(value));
    });
  const size_t length = static_cast<size_t>(offsets.back());
  connectivity.resize(0);
  // The connectivity's length follows from the offsets; DecodeArray checks
  // that the bytes hold it before anything of that size is reserved.
  std::vector<vtkIdType> ids;
  DecodeArray(connectivityArray,
    length,
    layout,
    what + " connectivity",
    true,
    [&](size_t i, long double value)
    {
      if (value < 0 || value >= piecePoints)
      {
        throw ReadError(what + " connectivity: point index " + CountText(value) + " at " +
                        std::to_string(i) + " out of range (" + std::to_string(piecePoints) +
                        " points in the piece)");
      }
      if (ids.empty())
      {
        ids.reserve(length);
      }
      ids.push_back(static_cast<vtkIdType>(value));
    });
  connectivity = std::move(ids);
}
}

ParsedMesh ParseVtp(std::string_view data)
{
  if (data.substr(0, 1 << 16).find("<VTKFile") == std::string_view::npos)
  {
    throw ReadError("not a VTK XML PolyData (.vtp) file (no VTKFile element)");
  }
  XmlDocument document = ParseXml(data);
  const XmlElement& root = document.Elements[0];
  if (root.Name != "VTKFile")
  {
    throw ReadError("not a VTK XML file (root element " + Quote(root.Name) + ")");
  }
  if (root.Get("type") != "PolyData")
  {
    throw ReadError("VTK XML file of type " + Quote(root.Get("type")) + ", not PolyData (.vtp)");
  }
  Layout layout;
  layout.Data = data;
  const std::string_view order = root.Get("byte_order");
  if (order != "LittleEndian" && order != "BigEndian" && !order.empty())
  {
    throw ReadError("unknown byte_order " + Quote(order));
  }
  layout.LittleEndian = order != "BigEndian";
  const std::string_view headerType = root.Get("header_type");
  if (!headerType.empty() && headerType != "UInt32" && headerType != "UInt64")
  {
    throw ReadError("unsupported header_type " + Quote(headerType) + " (UInt32 or UInt64)");
  }
  layout.HeaderBytes = headerType == "UInt64" ? 8 : 4;
  const std::string_view compressor = root.Get("compressor");
  if (!compressor.empty() && compressor != "vtkZLibDataCompressor" &&
      compressor != "vtkLZ4DataCompressor" && compressor != "vtkLZMADataCompressor")
  {
    throw ReadError("unknown compressor " + Quote(compressor));
  }
  layout.Compressor = std::string(compressor);
  layout.AppendedStart = document.AppendedStart;
  if (layout.AppendedStart != std::string::npos)
  {
    // The section ends at its closing tag (raw data may hold any byte, so
    // the last one counts).
    const size_t close = data.rfind("</AppendedData>");
    if (close == std::string_view::npos || close < layout.AppendedStart)
    {
      throw ReadError(
        vtkErrorCode::PrematureEndOfFileError, "AppendedData is not closed (truncated file?)");
    }
    layout.Data = data.substr(0, close);
  }
  if (const XmlElement* appended = document.Child(root, "AppendedData"))
  {
    const std::string_view encoding = appended->Get("encoding");
    if (encoding != "raw" && encoding != "base64")
    {
      throw ReadError("AppendedData: unknown encoding " + Quote(encoding));
    }
    layout.AppendedBase64 = encoding == "base64";
  }
  const XmlElement* polyData = document.Child(root, "PolyData");
  if (!polyData)
  {
    throw ReadError("no PolyData element");
  }

  ParsedMesh mesh;
  std::vector<vtkIdType> stripOffsets{ 0 }, stripConnectivity;
  // No count can exceed the file's bytes at the best credible compression.
  const long double countLimit = (layout.Compressor.empty() ? 1.0L : kMaxCompressionRatio) *
                                 static_cast<long double>(data.size());
  for (size_t p : polyData->Children)
  {
    const XmlElement& piece = document.Elements[p];
    if (piece.Name != "Piece")
    {
      continue;
    }
    const long long points = CountAttribute(piece, "NumberOfPoints", countLimit, data.size());
    const long long polys = CountAttribute(piece, "NumberOfPolys", countLimit, data.size());
    const long long strips = CountAttribute(piece, "NumberOfStrips", countLimit, data.size());
    const long long lines = CountAttribute(piece, "NumberOfLines", countLimit, data.size());
    const long long verts = CountAttribute(piece, "NumberOfVerts", countLimit, data.size());
    mesh.Lines += lines;
    const vtkIdType base = mesh.GetNumberOfPoints();
    if (points > 0)
    {
      const XmlElement* section = document.Child(piece, "Points");
      const XmlElement* array = section ? document.Child(*section, "DataArray") : nullptr;
      if (!array)
      {
        throw ReadError(
          "the piece declares " + std::to_string(points) + " points but has no Points array");
      }
      if (array->Get("NumberOfComponents") != "3")
      {
        throw ReadError("the Points array must have NumberOfComponents=\"3\"");
      }
      const size_t first = mesh.Points.size();
      DecodeArray(*array,
        static_cast<size_t>(points) * 3,
        layout,
        "Points",
        false,
        [&](size_t i, long double value)
        {
          if (!std::isfinite(value))
          {
            throw ReadError(
              "Points: non-finite coordinate (NaN or inf) at point " + std::to_string(i / 3));
          }
          if (i == 0)
          {
            mesh.Points.reserve(first + static_cast<size_t>(points) * 3);
          }
          mesh.Points.push_back(static_cast<double>(value));
        });
    }
    // Vertices and lines are not surfaces, but a file whose cells are
    // broken is refused whole, as VTK's reader would.
    std::vector<vtkIdType> offsets, connectivity;
    ReadCells(document,
      document.Child(piece, "Verts"),
      verts,
      points,
      layout,
      "Verts",
      offsets,
      connectivity);
    ReadCells(document,
      document.Child(piece, "Lines"),
      lines,
      points,
      layout,
      "Lines",
      offsets,
      connectivity);
    ReadCells(document,
      document.Child(piece, "Polys"),
      polys,
      points,
      layout,
      "Polys",
      offsets,
      connectivity);
    const vtkIdType start = static_cast<vtkIdType>(mesh.Connectivity.size());
    for (size_t c = 1; c < offsets.size(); ++c)
    {
      mesh.Offsets.push_back(start + offsets[c]);
    }
    for (vtkIdType id : connectivity)
    {
      mesh.Connectivity.push_back(base + id);
    }
    ReadCells(document,
      document.Child(piece, "Strips"),
      strips,
      points,
      layout,
      "Strips",
      offsets,
      connectivity);
    const vtkIdType stripStart = static_cast<vtkIdType>(stripConnectivity.size());
    for (size_t c = 1; c < offsets.size(); ++c)
    {
      stripOffsets.push_back(stripStart + offsets[c]);
    }
    for (vtkIdType id : connectivity)
    {
      stripConnectivity.push_back(base + id);
    }
  }
  // Strips become triangles after all polygons, alternating their winding as
  // vtkTriangleStrip does, so the faces come in the order VTK's reader and
  // triangle filter give.
  for (size_t s = 0; s + 1 < stripOffsets.size(); ++s)
  {
    const vtkIdType begin = stripOffsets[s], end = stripOffsets[s + 1];
    if (end - begin < 3)
    {
      throw ReadError(
        "strip " + std::to_string(s) + " has only " + std::to_string(end - begin) + " points");
    }
    for (vtkIdType k = begin; k + 2 < end; ++k)
    {
      const bool even = (k - begin) % 2 == 0;
      mesh.Connectivity.push_back(stripConnectivity[k + (even ? 0 : 1)]);
      mesh.Connectivity.push_back(stripConnectivity[k + (even ? 1 : 0)]);
      mesh.Connectivity.push_back(stripConnectivity[k + 2]);
      mesh.Offsets.push_back(static_cast<vtkIdType>(mesh.Connectivity.size()));
    }
  }
  CheckFaces(mesh);
  return mesh;
}
}
