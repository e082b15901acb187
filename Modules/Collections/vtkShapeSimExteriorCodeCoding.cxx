#include "vtkShapeSimExteriorCodeCoding.h"

#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimShapeDescriptor.h"

#include "vtkLZ4DataCompressor.h"
#include "vtkNew.h"
#include "vtkShapeSimErrorObserver.h"

#include <zstd.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

namespace
{
const char Tag[4] = { 'S', 'X', 'C', '1' };
constexpr size_t TagSize = sizeof(Tag);

const char TilesTag[4] = { 'S', 'X', 'C', '2' };
constexpr size_t TilesHeaderSize = sizeof(TilesTag) + 3;

// One decompression context per thread: the scans decode in parallel.
ZSTD_DCtx* ThreadContext()
{
  thread_local std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> context(
    ZSTD_createDCtx(), ZSTD_freeDCtx);
  return context.get();
}

// Tile `t` of a box in tiles of 2^shift: its first voxel and its size.
void TileBox(const int dims[3],
  const int shift[3],
  const int tiles[3],
  size_t t,
  size_t first[3],
  size_t size[3])
{
  const size_t index[3] = { t % static_cast<size_t>(tiles[0]),
    (t / static_cast<size_t>(tiles[0])) % static_cast<size_t>(tiles[1]),
    t / (static_cast<size_t>(tiles[0]) * static_cast<size_t>(tiles[1])) };
  for (int a = 0; a < 3; ++a)
  {
    first[a] = index[a] << shift[a];
    size[a] = std::min(static_cast<size_t>(1) << shift[a], static_cast<size_t>(dims[a]) - first[a]);
  }
}

// The tile's residuals (tile order, x fastest) from the box's codes.
void TileResiduals(const unsigned char* codes,
  const int dims[3],
  const size_t first[3],
  const size_t size[3],
  unsigned char* residuals)
{
  const size_t nx = static_cast<size_t>(dims[0]), plane = nx * static_cast<size_t>(dims[1]);
  for (size_t z = 0; z < size[2]; ++z)
  {
    for (size_t y = 0; y < size[1]; ++y)
    {
      const unsigned char* c = codes + (first[2] + z) * plane + (first[1] + y) * nx + first[0];
      const unsigned char* below = y ? c - nx : nullptr;
      const unsigned char* behind = z ? c - plane : nullptr;
      const unsigned char* corner = below && behind ? behind - nx : nullptr;
      unsigned char* r = residuals + (z * size[1] + y) * size[0];
      for (size_t x = 0; x < size[0]; ++x)
      {
        int predicted = 0;
        if (below || behind)
        {
          predicted = (below ? below[x] : 0) + (behind ? behind[x] : 0) - (corner ? corner[x] : 0);
        }
        else if (x)
        {
          predicted = c[x - 1];
        }
        r[x] = static_cast<unsigned char>(c[x] - predicted);
      }
    }
  }
}

bool AllEqual(const unsigned char* codes,
  const int dims[3],
  const size_t first[3],
  const size_t size[3],
  unsigned char& value)
{
  const size_t nx = static_cast<size_t>(dims[0]), plane = nx * static_cast<size_t>(dims[1]);
  value = codes[first[2] * plane + first[1] * nx + first[0]];
  for (size_t z = 0; z < size[2]; ++z)
  {
    for (size_t y = 0; y < size[1]; ++y)
    {
      const unsigned char* c = codes + (first[2] + z) * plane + (first[1] + y) * nx + first[0];
      for (size_t x = 0; x < size[0]; ++x)
      {
        if (c[x] != value)
        {
          return false;
        }
      }
    }
  }
  return true;
}

// One row of a tile from its residuals and the decoded rows below, behind
// and at their corner (rows of the box, never the row written: restrict
// lets the loop vectorise). Non-zero when the row has an inside code.
unsigned char PlanarRow(unsigned char* __restrict c,
  const unsigned char* __restrict r,
  const unsigned char* __restrict below,
  const unsigned char* __restrict behind,
  const unsigned char* __restrict corner,
  size_t n)
{
  unsigned char inside = 0;
  for (size_t x = 0; x < n; ++x)
  {
    const auto v = static_cast<unsigned char>(r[x] + below[x] + behind[x] - corner[x]);
    c[x] = v;
    inside |= static_cast<unsigned char>(v == vtkShapeSimShapeDescriptor::InsideCode);
  }
  return inside;
}

bool TilesOf(const int dims[3], const int shift[3], int tiles[3], size_t& count)
{
  count = 1;
  for (int a = 0; a < 3; ++a)
  {
    if (dims[a] < 1 || shift[a] < 1 || shift[a] > 10)
    {
      return false;
    }
    tiles[a] =
      static_cast<int>((static_cast<size_t>(dims[a]) + (size_t(1) << shift[a]) - 1) >> shift[a]);
    count *= static_cast<size_t>(tiles[a]);
  }
  return true;
}
}

bool vtkShapeSimExteriorCodeCoding::Encode(const unsigned char* codes,
  const int dims[3],
  std::string& blob,
  int level)
{
  const size_t nx = static_cast<size_t>(dims[0]), ny = static_cast<size_t>(dims[1]),
               nz = static_cast<size_t>(dims[2]);
  const size_t plane = nx * ny, size = plane * nz;
  std::vector<unsigned char> residuals(size);
  for (size_t z = 0; z < nz; ++z)
  {
    for (size_t y = 0; y < ny; ++y)
    {
      const size_t at = z * plane + y * nx;
      const unsigned char* c = codes + at;
      const unsigned char* below = y ? c - nx : nullptr;
      const unsigned char* behind = z ? c - plane : nullptr;
      const unsigned char* corner = below && behind ? behind - nx : nullptr;
      unsigned char* r = residuals.data() + at;
      for (size_t x = 0; x < nx; ++x)
      {
        const int predicted =
          (below ? below[x] : 0) + (behind ? behind[x] : 0) - (corner ? corner[x] : 0);
        r[x] = static_cast<unsigned char>(c[x] - predicted);
      }
    }
  }
  std::unique_ptr<ZSTD_CCtx, size_t (*)(ZSTD_CCtx*)> context(ZSTD_createCCtx(), ZSTD_freeCCtx);
  if (!context ||
      ZSTD_isError(ZSTD_CCtx_setParameter(context.get(), ZSTD_c_compressionLevel, level)) ||
      ZSTD_isError(ZSTD_CCtx_setParameter(context.get(), ZSTD_c_checksumFlag, 1)) ||
      ZSTD_isError(ZSTD_CCtx_setParameter(context.get(), ZSTD_c_contentSizeFlag, 1)))
  {
    return false;
  }
  blob.assign(TagSize + ZSTD_compressBound(size), '\0');
  std::memcpy(&blob[0], Tag, TagSize);
  const size_t packed =
    ZSTD_compress2(context.get(), &blob[TagSize], blob.size() - TagSize, residuals.data(), size);
  if (ZSTD_isError(packed))
  {
    blob.clear();
    return false;
  }
  blob.resize(TagSize + packed);
  return true;
}

std::string vtkShapeSimExteriorCodeCoding::CheckBlob(const std::string& blob, size_t size)
{
  if (blob.size() < TagSize || std::memcmp(blob.data(), Tag, TagSize) != 0)
  {
    return "the codes blob (" + std::to_string(blob.size()) + " bytes) is not tagged SXC1";
  }
  const char* frame = blob.data() + TagSize;
  const size_t frameSize = blob.size() - TagSize;
  const unsigned long long content = ZSTD_getFrameContentSize(frame, frameSize);
  if (content == ZSTD_CONTENTSIZE_ERROR || content == ZSTD_CONTENTSIZE_UNKNOWN)
  {
    return "the codes are not a zstd frame with its content size";
  }
  if (content != size)
  {
    return "the codes' zstd frame holds " + std::to_string(content) + " bytes, not codes_size " +
           std::to_string(size);
  }
  // One frame and nothing after it (a concatenation would decode more).
  const size_t compressed = ZSTD_findFrameCompressedSize(frame, frameSize);
  if (ZSTD_isError(compressed) || compressed != frameSize)
  {
    return "the codes blob is not one whole zstd frame";
  }
  return std::string();
}

std::string vtkShapeSimExteriorCodeCoding::Decode(const std::string& blob,
  const int dims[3],
  unsigned char* codes)
{
  const size_t nx = static_cast<size_t>(dims[0]), ny = static_cast<size_t>(dims[1]),
               nz = static_cast<size_t>(dims[2]);
  const size_t plane = nx * ny, size = plane * nz;
  const std::string wrong = CheckBlob(blob, size);
  if (!wrong.empty())
  {
    return wrong;
  }
  ZSTD_DCtx* context = ThreadContext();
  if (!context)
  {
    return "no memory for a zstd context";
  }
  const size_t got =
    ZSTD_decompressDCtx(context, codes, size, blob.data() + TagSize, blob.size() - TagSize);
  if (ZSTD_isError(got) || got != size)
  {
    return std::string("the codes do not decompress to codes_size bytes (") +
           (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short") + ")";
  }
  // c = prefix sums along y, then along z, of the residuals; plane by plane
  // so each plane is in cache for both.
  for (size_t z = 0; z < nz; ++z)
  {
    unsigned char* p = codes + z * plane;
    for (size_t y = 1; y < ny; ++y)
    {
      unsigned char* row = p + y * nx;
      const unsigned char* below = row - nx;
      for (size_t x = 0; x < nx; ++x)
      {
        row[x] = static_cast<unsigned char>(row[x] + below[x]);
      }
    }
    if (z)
    {
      const unsigned char* behind = p - plane;
      for (size_t v = 0; v < plane; ++v)
      {
        p[v] = static_cast<unsigned char>(p[v] + behind[v]);
      }
    }
  }
  return std::string();
}

std::string vtkShapeSimExteriorCodeCoding::DecodeLZ4(const std::string& blob,
  size_t size,
  unsigned char* codes)
{
  vtkNew<vtkLZ4DataCompressor> compressor;
  vtkNew<vtkShapeSimErrorObserver> quiet; // a corrupt block is reported by the caller
  quiet->ObserveErrorsOf(compressor);
  if (compressor->Uncompress(
        reinterpret_cast<const unsigned char*>(blob.data()), blob.size(), codes, size) != size)
  {
    return "the codes do not decompress to codes_size bytes";
  }
  return std::string();
}

//------------------------------------------------------------------------------
bool vtkShapeSimExteriorCodeCoding::EncodeTiles(const unsigned char* codes,
  const int dims[3],
  std::string& blob,
  int level,
  const int* shifts)
{
  const int shift[3] = { shifts ? shifts[0] : TileShiftX,
    shifts ? shifts[1] : TileShiftY,
    shifts ? shifts[2] : TileShiftZ };
  int tiles[3];
  size_t count = 0;
  if (!TilesOf(dims, shift, tiles, count))
  {
    return false;
  }
  std::unique_ptr<ZSTD_CCtx, size_t (*)(ZSTD_CCtx*)> context(ZSTD_createCCtx(), ZSTD_freeCCtx);
  if (!context ||
      ZSTD_isError(ZSTD_CCtx_setParameter(context.get(), ZSTD_c_compressionLevel, level)) ||
      ZSTD_isError(ZSTD_CCtx_setParameter(context.get(), ZSTD_c_minMatch, TileMinMatch)) ||
      ZSTD_isError(ZSTD_CCtx_setParameter(context.get(), ZSTD_c_checksumFlag, 1)) ||
      ZSTD_isError(ZSTD_CCtx_setParameter(context.get(), ZSTD_c_contentSizeFlag, 1)))
  {
    return false;
  }
  std::string directory, frames;
  // The largest tile: 2^shift voxels per axis, or the box where it is smaller.
  size_t most = 1;
  for (int a = 0; a < 3; ++a)
  {
    most *= std::min(size_t(1) << shift[a], static_cast<size_t>(dims[a]));
  }
  std::vector<unsigned char> residuals(most);
  std::string frame(ZSTD_compressBound(most), '\0');
  for (size_t t = 0; t < count; ++t)
  {
    size_t first[3], size[3];
    TileBox(dims, shift, tiles, t, first, size);
    unsigned char value = 0;
    if (AllEqual(codes, dims, first, size, value))
    {
      directory += static_cast<char>(TileConstant);
      directory += static_cast<char>(value);
      continue;
    }
    const size_t voxels = size[0] * size[1] * size[2];
    TileResiduals(codes, dims, first, size, residuals.data());
    bool inside = false;
    const size_t nx = static_cast<size_t>(dims[0]), plane = nx * static_cast<size_t>(dims[1]);
    for (size_t z = 0; z < size[2] && !inside; ++z)
    {
      for (size_t y = 0; y < size[1] && !inside; ++y)
      {
        inside = std::memchr(codes + (first[2] + z) * plane + (first[1] + y) * nx + first[0],
                   vtkShapeSimShapeDescriptor::InsideCode,
                   size[0]) != nullptr;
      }
    }
    const size_t packed =
      ZSTD_compress2(context.get(), &frame[0], frame.size(), residuals.data(), voxels);
    if (ZSTD_isError(packed))
    {
      blob.clear();
      return false;
    }
    directory += static_cast<char>(inside ? TileInside : TileCoded);
    for (size_t n = packed; true;)
    {
      const unsigned char low = static_cast<unsigned char>(n & 0x7f);
      n >>= 7;
      directory += static_cast<char>(n ? (low | 0x80) : low);
      if (!n)
      {
        break;
      }
    }
    frames.append(frame.data(), packed);
  }
  blob.assign(TilesTag, sizeof(TilesTag));
  for (int a = 0; a < 3; ++a)
  {
    blob += static_cast<char>(shift[a]);
  }
  blob += directory;
  blob += frames;
  return true;
}

std::string vtkShapeSimExteriorCodeCoding::CheckTilesHeader(const std::string& blob)
{
  if (blob.size() < TilesHeaderSize || std::memcmp(blob.data(), TilesTag, sizeof(TilesTag)) != 0)
  {
    return "the codes blob (" + std::to_string(blob.size()) + " bytes) is not tagged SXC2";
  }
  for (int a = 0; a < 3; ++a)
  {
    const int shift = static_cast<unsigned char>(blob[sizeof(TilesTag) + a]);
    if (shift < 1 || shift > 10)
    {
      return "the codes' tiles are 2^" + std::to_string(shift) + " voxels along axis " +
             std::to_string(a) + " (1 to 10 is a tile)";
    }
  }
  // At most 4 GB: the frames are found by 32-bit offsets.
  if (blob.size() > UINT32_MAX)
  {
    return "the codes blob has " + std::to_string(blob.size()) + " bytes";
  }
  return std::string();
}

std::string vtkShapeSimExteriorCodeCoding::ParseTiles(vtkShapeSimPendingCodes& p)
{
  const std::string& blob = p.Blob;
  std::string wrong = CheckTilesHeader(blob);
  if (!wrong.empty())
  {
    return wrong;
  }
  for (int a = 0; a < 3; ++a)
  {
    p.Shift[a] = static_cast<unsigned char>(blob[sizeof(TilesTag) + a]);
  }
  size_t count = 0;
  if (!TilesOf(p.Dims, p.Shift, p.Tiles, count))
  {
    return "the codes' box is empty";
  }
  // Every tile has at least two directory bytes.
  if (count > (blob.size() - TilesHeaderSize) / 2)
  {
    return "the codes blob (" + std::to_string(blob.size()) + " bytes) cannot hold the " +
           std::to_string(count) + " tiles of its box";
  }
  p.Start.assign(count, 0);
  p.Size.assign(count, 0);
  p.Kind.assign(count, TileConstant);
  p.Value.assign(count, 0);
  p.Ready.assign(count, 0);
  p.Remaining = count;
  p.Error.clear();
  const unsigned char* bytes = reinterpret_cast<const unsigned char*>(blob.data());
  const size_t end = blob.size();
  size_t at = TilesHeaderSize;
  uint64_t frames = 0;
  for (size_t t = 0; t < count; ++t)
  {
    if (at + 2 > end)
    {
      return "the codes' tile directory ends at tile " + std::to_string(t) + " of " +
             std::to_string(count);
    }
    const unsigned char kind = bytes[at++];
    p.Kind[t] = kind;
    if (kind == TileConstant)
    {
      p.Value[t] = bytes[at++];
      continue;
    }
    if (kind != TileCoded && kind != TileInside)
    {
      return "the codes' tile " + std::to_string(t) + " is of kind " + std::to_string(kind);
    }
    uint64_t size = 0;
    int bits = 0;
    for (;;)
    {
      if (at >= end || bits > 28)
      {
        return "the codes' tile " + std::to_string(t) + " has no readable frame size";
      }
      const unsigned char b = bytes[at++];
      size |= static_cast<uint64_t>(b & 0x7f) << bits;
      bits += 7;
      if (!(b & 0x80))
      {
        break;
      }
    }
    if (size == 0 || size > end)
    {
      return "the codes' tile " + std::to_string(t) + " has a frame of " + std::to_string(size) +
             " bytes";
    }
    p.Start[t] = static_cast<uint32_t>(frames); // relative until the directory's end is known
    p.Size[t] = static_cast<uint32_t>(size);
    frames += size;
    if (frames > end)
    {
      return "the codes' frames (" + std::to_string(frames) + " bytes) overrun the blob";
    }
  }
  if (at + frames != end)
  {
    return "the codes' frames are " + std::to_string(frames) + " bytes, the blob holds " +
           std::to_string(end - at) + " after the tile directory";
  }
  for (size_t t = 0; t < count; ++t)
  {
    if (p.Kind[t] == TileConstant)
    {
      continue;
    }
    p.Start[t] += static_cast<uint32_t>(at);
    size_t first[3], extent[3];
    TileBox(p.Dims, p.Shift, p.Tiles, t, first, extent);
    const char* frame = blob.data() + p.Start[t];
    const unsigned long long content = ZSTD_getFrameContentSize(frame, p.Size[t]);
    if (content != extent[0] * extent[1] * extent[2])
    {
      return "the codes' tile " + std::to_string(t) + " is not a zstd frame of its " +
             std::to_string(extent[0] * extent[1] * extent[2]) + " voxels";
    }
    const size_t compressed = ZSTD_findFrameCompressedSize(frame, p.Size[t]);
    if (ZSTD_isError(compressed) || compressed != p.Size[t])
    {
      return "the codes' tile " + std::to_string(t) + " is not one whole zstd frame";
    }
  }
  return std::string();
}

bool vtkShapeSimExteriorCodeCoding::DecodeTile(vtkShapeSimPendingCodes& p,
  size_t t,
  unsigned char* codes)
{
  if (t >= p.Ready.size() || p.Ready[t])
  {
    return true;
  }
  p.Ready[t] = 1;
  --p.Remaining;
  size_t first[3], size[3];
  TileBox(p.Dims, p.Shift, p.Tiles, t, first, size);
  const size_t nx = static_cast<size_t>(p.Dims[0]), plane = nx * static_cast<size_t>(p.Dims[1]);
  unsigned char* origin = codes + first[2] * plane + first[1] * nx + first[0];
  if (p.Kind[t] == TileConstant)
  {
    for (size_t z = 0; z < size[2]; ++z)
    {
      for (size_t y = 0; y < size[1]; ++y)
      {
        std::memset(origin + z * plane + y * nx, p.Value[t], size[0]);
      }
    }
    return true;
  }
  auto fail = [&](const std::string& reason)
  {
    if (p.Error.empty())
    {
      p.Error = "the codes' tile " + std::to_string(t) + " " + reason;
    }
    return false;
  };
  const size_t voxels = size[0] * size[1] * size[2];
  // The tile's rows are far apart in the box: their cache lines are asked
  // for now, and arrive while zstd decodes.
  for (size_t z = 0; z < size[2]; ++z)
  {
    for (size_t y = 0; y < size[1]; ++y)
    {
      const unsigned char* row = origin + z * plane + y * nx;
      __builtin_prefetch(row, 1);
      __builtin_prefetch(row + size[0] - 1, 1);
    }
  }
  thread_local std::vector<unsigned char> residuals;
  residuals.resize(std::max(residuals.size(), voxels));
  ZSTD_DCtx* context = ThreadContext();
  if (!context)
  {
    return fail("cannot be decoded: no memory for a zstd context");
  }
  const size_t got =
    ZSTD_decompressDCtx(context, residuals.data(), voxels, p.Blob.data() + p.Start[t], p.Size[t]);
  if (ZSTD_isError(got) || got != voxels)
  {
    return fail(std::string("does not decompress to its voxels (") +
                (ZSTD_isError(got) ? ZSTD_getErrorName(got) : "short") + ")");
  }
  // The planar sums, row by row into the box: each row from the rows below
  // and behind it, already decoded (a zero row outside the tile), in one
  // loop that also finds the inside codes.
  static const unsigned char zeros[size_t(1) << 10] = { 0 };
  const unsigned char* r = residuals.data();
  unsigned char inside = 0;
  for (size_t z = 0; z < size[2]; ++z)
  {
    for (size_t y = 0; y < size[1]; ++y, r += size[0])
    {
      unsigned char* c = origin + z * plane + y * nx;
      if (!y && !z)
      {
        unsigned char previous = 0;
        for (size_t x = 0; x < size[0]; ++x)
        {
          previous = static_cast<unsigned char>(previous + r[x]);
          c[x] = previous;
          inside |= previous == vtkShapeSimShapeDescriptor::InsideCode;
        }
        continue;
      }
      inside |= PlanarRow(
        c, r, y ? c - nx : zeros, z ? c - plane : zeros, y && z ? c - plane - nx : zeros, size[0]);
    }
  }
  // The directory says which tiles hold inside codes: Unpack lists the
  // inside voxels from those alone.
  if ((inside != 0) != (p.Kind[t] == TileInside))
  {
    // No inside code is left that the voxel lists do not have.
    for (size_t z = 0; z < size[2]; ++z)
    {
      for (size_t y = 0; y < size[1]; ++y)
      {
        std::memset(origin + z * plane + y * nx, 0, size[0]);
      }
    }
    return fail(inside ? "holds inside codes its directory does not list"
                       : "holds no inside code, as its directory says it does");
  }
  return true;
}

void vtkShapeSimExteriorCodeCoding::TileBounds(const vtkShapeSimPendingCodes& p,
  size_t t,
  size_t from[3],
  size_t to[3])
{
  size_t size[3];
  TileBox(p.Dims, p.Shift, p.Tiles, t, from, size);
  for (int a = 0; a < 3; ++a)
  {
    to[a] = from[a] + size[a];
  }
}

std::string vtkShapeSimExteriorCodeCoding::DecodeTiles(const std::string& blob,
  const int dims[3],
  unsigned char* codes)
{
  thread_local vtkShapeSimPendingCodes pending;
  pending.Blob.assign(blob);
  std::copy(dims, dims + 3, pending.Dims);
  std::string wrong = ParseTiles(pending);
  if (!wrong.empty())
  {
    return wrong;
  }
  for (size_t t = 0; t < pending.Ready.size(); ++t)
  {
    if (!DecodeTile(pending, t, codes))
    {
      return pending.Error;
    }
  }
  return std::string();
}
