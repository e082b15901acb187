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
//
// Format version 4 ("SXC2", EncodeTiles): the box in tiles of 32 x 16 x 16
// voxels (smaller at its far faces), each coded on its own so that the
// re-rank decodes only the tiles a score reads (vtkShapeSimPendingCodes;
// Documentation/scaling.md, "Decoding only what the score reads"):
//   "SXC2", three bytes: log2 of the tile's size along x, y, z (1 to 10);
//   per tile, x fastest then y then z: a kind byte, TileConstant followed by
//   the tile's one code, or TileCoded / TileInside (a coded tile without /
//   with inside codes) followed by its frame's size (LEB128, 1 to 5 bytes);
//   then the coded tiles' frames in tile order, nothing after them.
// A frame is one zstd frame (content size and checksum in its header) of the
// tile's planar residuals as above with the tile's faces as the box's
// (neighbours outside the tile are 0), except that its first row (y = z =
// 0 in the tile) is coded as differences along x.
#ifndef vtkShapeSimExteriorCodeCoding_h
#define vtkShapeSimExteriorCodeCoding_h

#include "ShapeSimCollectionsModule.h"

#include <cstddef>
#include <string>

struct vtkShapeSimPendingCodes;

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

  // Format version 4. The tile kinds of the directory.
  enum TileKind : unsigned char
  {
    TileConstant = 0,
    TileCoded = 1,
    TileInside = 2
  };
  // The tile size the index writes, as log2 per axis, and its zstd level and
  // minimum match (chosen by size, Documentation/scaling.md).
  static constexpr int TileShiftX = 5, TileShiftY = 4, TileShiftZ = 4;
  static constexpr int TileLevel = 12, TileMinMatch = 7;
  // `codes` as a version-4 blob; false only when zstd fails. `level` and
  // `shifts` for the benchmark.
  static bool EncodeTiles(const unsigned char* codes,
    const int dims[3],
    std::string& blob,
    int level = TileLevel,
    const int* shifts = nullptr);
  // The tag and tile sizes of a version-4 blob, what can be checked before
  // anything is allocated: "" or the reason it is corrupt.
  static std::string CheckTilesHeader(const std::string& blob);
  // Reads the directory of pending.Blob (a version-4 blob of a box of
  // pending.Dims) into `pending` (tiles, kinds, frames; nothing Ready),
  // checking every size in it and every frame's header against its tile:
  // "" or the reason it is corrupt.
  static std::string ParseTiles(vtkShapeSimPendingCodes& pending);
  // Decodes tile `tile` of a parsed `pending` into the box `codes` (marks it
  // Ready). False, with pending.Error, when its frame is corrupt or its
  // inside codes are not as the directory says.
  static bool DecodeTile(vtkShapeSimPendingCodes& pending, size_t tile, unsigned char* codes);
  // The voxels [from, to) per axis of tile `tile` of a parsed `pending`.
  static void TileBounds(const vtkShapeSimPendingCodes& pending,
    size_t tile,
    size_t from[3],
    size_t to[3]);
  // The whole box of a version-4 blob. "" or the reason.
  static std::string DecodeTiles(const std::string& blob, const int dims[3], unsigned char* codes);
};

#endif
