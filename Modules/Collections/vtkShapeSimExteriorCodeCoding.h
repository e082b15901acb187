// How an index entry's exterior-distance codes (the `ExteriorBin` box) are
// stored: a private header of the module (the index and its tests), outside
// the wrapped and installed surface.
//
// Format version 2 (this coding): a 4-byte tag "SXC1", then one zstd frame
// (content size and checksum in its header) of the residuals of the planar
// predictor across y and z, r = c - c[y-1] - c[z-1] + c[y-1][z-1] modulo 256
// (out-of-box neighbours are 0). The codes are a quantised distance, smooth
// across the box, so 83 % of the residuals are 0 and 98 % are -1..1; the
// predictor runs across rows, not along x, so decoding is two prefix sums
// of whole rows (vectorised). Measured in Documentation/scaling.md,
// "Compact re-rank data". Format version 1: one LZ4 block of the codes.
#ifndef vtkShapeSimExteriorCodeCoding_h
#define vtkShapeSimExteriorCodeCoding_h

#include "ShapeSimCollectionsModule.h"

#include <cstddef>
#include <string>

class SHAPESIMCOLLECTIONS_EXPORT vtkShapeSimExteriorCodeCoding
{
public:
  // The zstd level the index writes with (encode ~50 ms per entry at
  // resolution 32, ~1/20 of describing it).
  static constexpr int Level = 9;

  // `codes` (dims[0] * dims[1] * dims[2] of them, x fastest) as a version-2
  // blob, at zstd level `level` (the index writes at Level; others for the
  // benchmark); false only when zstd fails.
  static bool Encode(const unsigned char* codes,
    const int dims[3],
    std::string& blob,
    int level = Level);

  // What can be checked of a version-2 blob before anything is allocated
  // for it: its tag, one whole frame, and a content size equal to `size`.
  // "" or the reason it is corrupt.
  static std::string CheckBlob(const std::string& blob, size_t size);

  // Decodes a version-2 blob into `codes` (dims[0] * dims[1] * dims[2]
  // bytes, allocated by the caller after CheckBlob). "" or the reason.
  static std::string Decode(const std::string& blob, const int dims[3], unsigned char* codes);

  // The same for a version-1 blob (an LZ4 block).
  static std::string DecodeLZ4(const std::string& blob, size_t size, unsigned char* codes);
};

#endif
