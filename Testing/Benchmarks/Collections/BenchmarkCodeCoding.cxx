// The index's coding of the exterior codes (issue 13, "compact re-rank
// data"), measured on the entries of an index of either format version:
//  - size per entry: the raw box, format 1's LZ4 block, format 2's blob
//    ("SXC1" + zstd of planar residuals), and format 2 of the codes clamped
//    at a band T (every exterior code above T stored as T: what a band of
//    T bins around the surface would store);
//  - CPU time per entry (this thread's clock), one thread: encoding (formats 2 and 4), decoding
//    (formats 1, 2 and every tile of 4, the median of --repeats), and the voxel lists the re-rank
//    builds after decoding (vtkShapeSimDescriptorMatching::BuildVoxelLists);
//  - with --pairs: every entry against every other as the re-rank scores it
//    (vtkShapeSimDescriptorMatching::Compare, the matcher's defaults): which
//    of B's box voxels the final pose reads and the largest exterior code
//    read, and, per band T, how many scores and per-query top 10s are
//    unchanged when B's codes are clamped at T.
// Prints the machine's load with the figures: the machine is shared.
//   build/bin/BenchmarkCodeCoding --index X.db [--repeats 20] [--pairs]
//       [--bands 8,16,32,64,128]
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimExteriorCodeCoding.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeIndexRows.h"

#include "vtkLZ4DataCompressor.h"
#include "vtkNew.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

// This thread's CPU time: the machine is shared, wall time would count the
// other sessions' work.
struct Clock
{
  using time_point = double;
  static double now()
  {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
};

namespace
{
std::string Load()
{
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

double Seconds(Clock::time_point start)
{
  return Clock::now() - start;
}

double Median(std::vector<double> values)
{
  std::sort(values.begin(), values.end());
  return values.empty() ? 0.0 : values[values.size() / 2];
}

double Mean(const std::vector<double>& values)
{
  double sum = 0.0;
  for (double v : values)
  {
    sum += v;
  }
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

std::vector<int> ParseList(const std::string& text)
{
  std::vector<int> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
  {
    values.push_back(std::atoi(item.c_str()));
  }
  return values;
}

// B's codes with every exterior code above `band` stored as `band`.
vtkShapeSimPreparedShape Clamped(const vtkShapeSimPreparedShape& shape, int band)
{
  vtkShapeSimPreparedShape clamped = shape;
  for (unsigned char& c : clamped.Codes)
  {
    if (c != vtkShapeSimShapeDescriptor::InsideCode && c > band)
    {
      c = static_cast<unsigned char>(band);
    }
  }
  return clamped;
}

// The box voxels of `b` the final score reads for `a`'s voxels in the pose
// of `result` (the lookup of the matcher's Pass, in the same float
// arithmetic), and the largest exterior code among them.
void Reads(const vtkShapeSimPreparedShape& a,
  const vtkShapeSimPreparedShape& b,
  const vtkShapeSimMatchResult& result,
  std::set<size_t>& read,
  int& largest)
{
  float m[9];
  for (int i = 0; i < 9; ++i)
  {
    m[i] = static_cast<float>(result.Rotation[i]);
  }
  const int nx = 2 * b.Half[0], ny = 2 * b.Half[1], nz = 2 * b.Half[2];
  const float hx = static_cast<float>(b.Half[0] + result.Translation[0] * a.Resolution),
              hy = static_cast<float>(b.Half[1] + result.Translation[1] * a.Resolution),
              hz = static_cast<float>(b.Half[2] + result.Translation[2] * a.Resolution);
  for (size_t v = 0; v < a.CountOccupied(); ++v)
  {
    const float x = a.Voxels[3 * v], y = a.Voxels[3 * v + 1], z = a.Voxels[3 * v + 2];
    const float u = m[0] * x + m[1] * y + m[2] * z + hx;
    const float w = m[3] * x + m[4] * y + m[5] * z + hy;
    const float t = m[6] * x + m[7] * y + m[8] * z + hz;
    if (u < 0.0f || w < 0.0f || t < 0.0f)
    {
      continue;
    }
    const int i = static_cast<int>(u), j = static_cast<int>(w), k = static_cast<int>(t);
    if (i >= nx || j >= ny || k >= nz)
    {
      continue;
    }
    const size_t at = (static_cast<size_t>(k) * ny + j) * nx + i;
    read.insert(at);
    if (b.Codes[at] != vtkShapeSimShapeDescriptor::InsideCode)
    {
      largest = std::max(largest, static_cast<int>(b.Codes[at]));
    }
  }
}
}

int main(int argc, char* argv[])
{
  std::string path;
  int repeats = 20;
  bool pairs = false;
  std::vector<int> bands = { 8, 16, 32, 64, 128 };
  std::vector<int> levels = { 1, 3, 6, 9, 15, 19 };
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg == "--index" && i + 1 < argc)
      path = argv[++i];
    else if (arg == "--repeats" && i + 1 < argc)
      repeats = std::max(1, std::atoi(argv[++i]));
    else if (arg == "--bands" && i + 1 < argc)
      bands = ParseList(argv[++i]);
    else if (arg == "--levels" && i + 1 < argc)
      levels = ParseList(argv[++i]);
    else if (arg == "--pairs")
      pairs = true;
    else
    {
      std::cerr << "usage: BenchmarkCodeCoding --index X.db [--repeats 20] [--pairs] [--bands "
                   "8,16,32,64,128] [--levels 1,3,6,9,15,19]\n";
      return 1;
    }
  }
  if (path.empty())
  {
    std::cerr << "BenchmarkCodeCoding: --index X.db is needed\n";
    return 1;
  }
  std::cout << "load average at start " << Load() << "\n";
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(index);
  if (!index->Open(path, false))
  {
    std::cerr << path << ": " << errors->GetLastError() << "\n";
    return 2;
  }
  std::vector<vtkShapeSimPackedEntry> rows;
  vtkShapeSimShapeIndexRows::ReadPacked(index,
    1 << 20,
    [&](std::vector<vtkShapeSimPackedEntry>& batch)
    {
      rows = std::move(batch);
      return true;
    });
  std::cout << path << ": format version " << index->GetFileFormatVersion() << ", " << rows.size()
            << " entries, resolution " << index->GetResolution() << ", " << index->GetNumberOfBins()
            << " bins\n";
  if (rows.empty())
  {
    return 2;
  }

  std::vector<vtkShapeSimPreparedShape> shapes(rows.size());
  std::vector<double> raw, stored, lz4Size, v2Size, encode, decodeLZ4, decodeV2, lists;
  std::vector<double> v4Size, encodeV4, decodeV4;
  std::vector<std::vector<double>> bandSize(bands.size());
  std::vector<std::vector<double>> bandFraction(bands.size());
  std::vector<double> inside, zero;
  std::vector<std::vector<double>> levelSize(levels.size()), levelTime(levels.size());
  vtkNew<vtkLZ4DataCompressor> lz4;
  for (size_t r = 0; r < rows.size(); ++r)
  {
    std::string error;
    if (!vtkShapeSimShapeIndexRows::Unpack(index, rows[r], shapes[r], &error) ||
        !vtkShapeSimDescriptorMatching::DecodePending(shapes[r]))
    {
      std::cerr << path << ": " << error << shapes[r].Pending.Error << "\n";
      return 2;
    }
    const std::vector<unsigned char>& codes = shapes[r].Codes;
    const size_t n = codes.size();
    raw.push_back(static_cast<double>(n));
    stored.push_back(static_cast<double>(rows[r].Codes.size()));
    std::string block(lz4->GetMaximumCompressionSpace(n), '\0');
    block.resize(
      lz4->Compress(codes.data(), n, reinterpret_cast<unsigned char*>(&block[0]), block.size()));
    lz4Size.push_back(static_cast<double>(block.size()));
    std::string blob;
    auto start = Clock::now();
    if (!vtkShapeSimExteriorCodeCoding::Encode(codes.data(), rows[r].Dims, blob))
    {
      std::cerr << "cannot encode " << rows[r].Path << "\n";
      return 2;
    }
    encode.push_back(Seconds(start));
    v2Size.push_back(static_cast<double>(blob.size()));
    std::string tiles;
    start = Clock::now();
    if (!vtkShapeSimExteriorCodeCoding::EncodeTiles(codes.data(), rows[r].Dims, tiles))
    {
      std::cerr << "cannot encode " << rows[r].Path << " in tiles\n";
      return 2;
    }
    encodeV4.push_back(Seconds(start));
    v4Size.push_back(static_cast<double>(tiles.size()));
    for (size_t l = 0; l < levels.size(); ++l)
    {
      std::string other;
      start = Clock::now();
      vtkShapeSimExteriorCodeCoding::Encode(codes.data(), rows[r].Dims, other, levels[l]);
      levelTime[l].push_back(Seconds(start));
      levelSize[l].push_back(static_cast<double>(other.size()));
    }
    std::vector<unsigned char> decoded(n);
    std::vector<double> tl, tz, t4;
    for (int k = 0; k < repeats; ++k)
    {
      start = Clock::now();
      const std::string a = vtkShapeSimExteriorCodeCoding::DecodeLZ4(block, n, decoded.data());
      tl.push_back(Seconds(start));
      if (!a.empty() || decoded != codes)
      {
        std::cerr << "LZ4 round trip differs for " << rows[r].Path << "\n";
        return 2;
      }
      start = Clock::now();
      const std::string b =
        vtkShapeSimExteriorCodeCoding::Decode(blob, rows[r].Dims, decoded.data());
      tz.push_back(Seconds(start));
      if (!b.empty() || decoded != codes)
      {
        std::cerr << "format 2 round trip differs for " << rows[r].Path << "\n";
        return 2;
      }
      start = Clock::now();
      const std::string c =
        vtkShapeSimExteriorCodeCoding::DecodeTiles(tiles, rows[r].Dims, decoded.data());
      t4.push_back(Seconds(start));
      if (!c.empty() || decoded != codes)
      {
        std::cerr << "format 4 round trip differs for " << rows[r].Path << "\n";
        return 2;
      }
    }
    decodeLZ4.push_back(Median(tl));
    decodeV2.push_back(Median(tz));
    decodeV4.push_back(Median(t4));
    std::vector<double> tv;
    vtkShapeSimPreparedShape copy;
    copy.Half[0] = shapes[r].Half[0];
    copy.Half[1] = shapes[r].Half[1];
    copy.Half[2] = shapes[r].Half[2];
    copy.Codes = codes;
    for (int k = 0; k < std::max(1, repeats / 4); ++k)
    {
      start = Clock::now();
      vtkShapeSimDescriptorMatching::BuildVoxelLists(copy);
      tv.push_back(Seconds(start));
    }
    lists.push_back(Median(tv));
    size_t in = 0, zeros = 0;
    for (unsigned char c : codes)
    {
      in += c == vtkShapeSimShapeDescriptor::InsideCode;
      zeros += c == 0;
    }
    inside.push_back(static_cast<double>(in) / static_cast<double>(n));
    zero.push_back(static_cast<double>(zeros) / static_cast<double>(n));
    for (size_t t = 0; t < bands.size(); ++t)
    {
      const vtkShapeSimPreparedShape clamped = Clamped(shapes[r], bands[t]);
      size_t within = 0;
      for (unsigned char c : codes)
      {
        within += c == vtkShapeSimShapeDescriptor::InsideCode || c <= bands[t];
      }
      bandFraction[t].push_back(static_cast<double>(within) / static_cast<double>(n));
      std::string banded;
      vtkShapeSimExteriorCodeCoding::Encode(clamped.Codes.data(), rows[r].Dims, banded);
      bandSize[t].push_back(static_cast<double>(banded.size()));
    }
  }
  std::printf("per entry (mean over %zu entries):\n", rows.size());
  std::printf("  box %.0f voxels (%.2f %% inside, %.2f %% code 0)\n",
    Mean(raw),
    100.0 * Mean(inside),
    100.0 * Mean(zero));
  std::printf("  stored codes blob %.0f bytes\n", Mean(stored));
  std::printf(
    "  format 1 (LZ4 block) %.0f bytes (%.2fx)\n", Mean(lz4Size), Mean(raw) / Mean(lz4Size));
  std::printf("  format 2 (SXC1 + zstd %d of planar residuals) %.0f bytes (%.2fx; %.2fx smaller "
              "than LZ4)\n",
    vtkShapeSimExteriorCodeCoding::Level,
    Mean(v2Size),
    Mean(raw) / Mean(v2Size),
    Mean(lz4Size) / Mean(v2Size));
  std::printf("  encode format 2: %.2f ms\n", 1e3 * Mean(encode));
  std::printf("  format 4 (SXC2: tiles of %dx%dx%d, zstd %d, min match %d) %.0f bytes (%.2fx), "
              "encode %.2f ms, decode of every tile (median of %d) %.3f ms\n",
    1 << vtkShapeSimExteriorCodeCoding::TileShiftX,
    1 << vtkShapeSimExteriorCodeCoding::TileShiftY,
    1 << vtkShapeSimExteriorCodeCoding::TileShiftZ,
    vtkShapeSimExteriorCodeCoding::TileLevel,
    vtkShapeSimExteriorCodeCoding::TileMinMatch,
    Mean(v4Size),
    Mean(raw) / Mean(v4Size),
    1e3 * Mean(encodeV4),
    repeats,
    1e3 * Mean(decodeV4));
  for (size_t l = 0; l < levels.size(); ++l)
  {
    std::printf("    at zstd level %d: %.0f bytes, encode %.2f ms\n",
      levels[l],
      Mean(levelSize[l]),
      1e3 * Mean(levelTime[l]));
  }
  std::printf("  decode (median of %d, one thread): format 1 %.3f ms, format 2 %.3f ms (%.2fx)\n",
    repeats,
    1e3 * Mean(decodeLZ4),
    1e3 * Mean(decodeV2),
    Mean(decodeV2) / Mean(decodeLZ4));
  std::printf("  voxel lists after decoding: %.3f ms\n", 1e3 * Mean(lists));
  for (size_t t = 0; t < bands.size(); ++t)
  {
    std::printf("  band T = %d bins: %.2f %% of the box within it (inside included); format 2 of "
                "the clamped codes %.0f bytes\n",
      bands[t],
      100.0 * Mean(bandFraction[t]),
      Mean(bandSize[t]));
  }
  std::cout << "load average after the sizes " << Load() << "\n";
  if (!pairs)
  {
    return 0;
  }

  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  const size_t n = shapes.size();
  std::vector<std::vector<double>> exact(n, std::vector<double>(n, 0.0));
  std::vector<double> readFraction;
  int largestRead = 0;
  std::vector<int> largestPerPair;
  auto start = Clock::now();
  for (size_t a = 0; a < n; ++a)
  {
    for (size_t b = 0; b < n; ++b)
    {
      if (a == b)
      {
        continue;
      }
      const vtkShapeSimMatchResult result =
        vtkShapeSimDescriptorMatching::Compare(matcher, shapes[a], shapes[b]);
      exact[a][b] = result.NVE;
      std::set<size_t> read;
      int largest = 0;
      Reads(shapes[a], shapes[b], result, read, largest);
      readFraction.push_back(
        static_cast<double>(read.size()) / static_cast<double>(shapes[b].Codes.size()));
      largestPerPair.push_back(largest);
      largestRead = std::max(largestRead, largest);
    }
  }
  const double compareSeconds = Seconds(start);
  std::sort(largestPerPair.begin(), largestPerPair.end());
  std::printf("pairs: %zu ordered pairs, %.1f ms per Compare (load %s)\n",
    n * (n - 1),
    1e3 * compareSeconds / static_cast<double>(n * (n - 1)),
    Load().c_str());
  std::printf("  final pose: reads %.3f %% of B's box on average (max %.3f %%); largest exterior "
              "code read: median %d, 90th percentile %d, max %d of %d bins\n",
    100.0 * Mean(readFraction),
    100.0 * *std::max_element(readFraction.begin(), readFraction.end()),
    largestPerPair[largestPerPair.size() / 2],
    largestPerPair[largestPerPair.size() * 9 / 10],
    largestRead,
    index->GetNumberOfBins());
  auto top = [n](const std::vector<double>& scores, size_t self, size_t k = 10)
  {
    std::vector<size_t> order;
    for (size_t b = 0; b < n; ++b)
    {
      if (b != self)
      {
        order.push_back(b);
      }
    }
    std::stable_sort(
      order.begin(), order.end(), [&](size_t x, size_t y) { return scores[x] < scores[y]; });
    order.resize(std::min<size_t>(k, order.size()));
    return order;
  };
  for (size_t t = 0; t < bands.size(); ++t)
  {
    std::vector<vtkShapeSimPreparedShape> clamped;
    for (const auto& shape : shapes)
    {
      clamped.push_back(Clamped(shape, bands[t]));
    }
    size_t equal = 0, topSame = 0, firstSame = 0;
    double worst = 0.0;
    for (size_t a = 0; a < n; ++a)
    {
      std::vector<double> scores(n, 0.0);
      for (size_t b = 0; b < n; ++b)
      {
        if (a == b)
        {
          continue;
        }
        scores[b] = vtkShapeSimDescriptorMatching::Compare(matcher, shapes[a], clamped[b]).NVE;
        equal += scores[b] == exact[a][b];
        worst = std::max(worst, std::fabs(scores[b] - exact[a][b]) / exact[a][b]);
      }
      topSame += top(scores, a) == top(exact[a], a);
      firstSame += top(scores, a, 1) == top(exact[a], a, 1);
    }
    std::printf("  band T = %d: %zu of %zu scores bitwise unchanged, largest relative change "
                "%.3g; top 10 unchanged for %zu of %zu queries, top 1 for %zu\n",
      bands[t],
      equal,
      n * (n - 1),
      worst,
      topSame,
      n,
      firstSame);
  }
  std::cout << "load average at end " << Load() << "\n";
  return 0;
}
