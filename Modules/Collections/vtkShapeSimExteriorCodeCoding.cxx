#include "vtkShapeSimExteriorCodeCoding.h"

#include "vtkLZ4DataCompressor.h"
#include "vtkNew.h"
#include "vtkShapeSimErrorObserver.h"

#include <zstd.h>

#include <cstring>
#include <memory>
#include <vector>

namespace
{
const char Tag[4] = { 'S', 'X', 'C', '1' };
constexpr size_t TagSize = sizeof(Tag);

// One decompression context per thread: the scans decode in parallel.
ZSTD_DCtx* ThreadContext()
{
  thread_local std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> context(
    ZSTD_createDCtx(), ZSTD_freeDCtx);
  return context.get();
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
