// The re-rank's cost per entry (issue 13): the first --entries rows of an
// index decoded once (vtkShapeSimShapeIndexRows::Unpack: zstd, the planar
// predictor's sums, the voxel lists), then --queries of them, taken at
// random with --seed, compared with every decoded entry by
// vtkShapeSimDescriptorMatching::Compare (the matcher's defaults, with
// --reflection mirrors AllowReflection on), one thread. Prints this thread's
// CPU time per Unpack (into one reused shape, as the search's threads do)
// and per Compare; with --out FILE writes every
// result, one line per pair (query, entry, NVE, NVE_AB, NVE_BA, symmetric
// difference, candidates tried, reflected, transform) with doubles in C99
// hexadecimal (%a), so that two builds can be compared bit for bit with
// diff. The machine is shared: alternate the builds.
//   build/bin/BenchmarkRerank --index X.db [--entries 300] [--queries 5]
//       [--seed 1] [--reflection proper|mirrors] [--repeats 1] [--out FILE]
//       [--criterion outside|nve] [--refine all|rotation|none] [--width 16|8|1]
// (--criterion: the matcher's PoseCriterion, OutsideFractions by default;
// --refine: RefinePose and RefineTranslation, both on by default; --width:
// the voxel passes' lanes, vtkShapeSimDescriptorMatching::SetPassWidth,
// the widest available by default.)
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeIndexRows.h"

#include "vtkNew.h"

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace
{
// This thread's CPU seconds: the machine is shared, wall time would count
// the other sessions' work.
double ThreadSeconds()
{
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::string Load()
{
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

int Usage()
{
  std::cerr << "usage: BenchmarkRerank --index X.db [--entries 300] [--queries 5] [--seed 1] "
               "[--reflection proper|mirrors] [--repeats 1] [--out FILE] [--criterion "
               "outside|nve] [--refine all|rotation|none] [--width 16|8|1]\n";
  return 1;
}
}

int main(int argc, char* argv[])
{
  std::string path, out, reflection = "proper", criterion = "outside", refine = "all";
  long long entries = 300;
  int queries = 5, repeats = 1, width = 0;
  unsigned long long seed = 1;
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (i + 1 >= argc)
    {
      return Usage();
    }
    const std::string value = argv[++i];
    if (arg == "--index")
      path = value;
    else if (arg == "--out")
      out = value;
    else if (arg == "--reflection" && (value == "proper" || value == "mirrors"))
      reflection = value;
    else if (arg == "--criterion" && (value == "outside" || value == "nve"))
      criterion = value;
    else if (arg == "--refine" && (value == "all" || value == "rotation" || value == "none"))
      refine = value;
    else if (arg == "--width")
      width = std::atoi(value.c_str());
    else if (arg == "--entries")
      entries = std::atoll(value.c_str());
    else if (arg == "--queries")
      queries = std::atoi(value.c_str());
    else if (arg == "--repeats")
      repeats = std::atoi(value.c_str());
    else if (arg == "--seed")
      seed = std::strtoull(value.c_str(), nullptr, 10);
    else
      return Usage();
  }
  if (path.empty() || entries < 1 || queries < 1 || repeats < 1)
  {
    return Usage();
  }
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(index);
  if (!index->Open(path, false))
  {
    std::cerr << path << ": " << errors->GetLastError() << "\n";
    return 2;
  }
  std::vector<vtkShapeSimPackedEntry> rows;
  if (!vtkShapeSimShapeIndexRows::ReadPacked(index,
        1024,
        [&](std::vector<vtkShapeSimPackedEntry>& batch)
        {
          for (auto& row : batch)
          {
            if (static_cast<long long>(rows.size()) < entries)
            {
              rows.push_back(std::move(row));
            }
          }
          return static_cast<long long>(rows.size()) < entries;
        }))
  {
    std::cerr << path << ": " << errors->GetLastError() << "\n";
    return 2;
  }
  if (rows.empty())
  {
    std::cerr << path << ": no entries\n";
    return 2;
  }
  std::cout << "load at start " << Load() << "\n";
  std::vector<vtkShapeSimPreparedShape> shapes(rows.size());
  for (size_t r = 0; r < rows.size(); ++r)
  {
    std::string error;
    if (!vtkShapeSimShapeIndexRows::Unpack(index, rows[r], shapes[r], &error) ||
        !vtkShapeSimDescriptorMatching::DecodePending(shapes[r]))
    {
      std::cerr << path << ": " << error << shapes[r].Pending.Error << "\n";
      return 2;
    }
  }
  // Timed as the search decodes: every row into one reused shape per thread
  // (once through all rows first, so that its memory has grown to the
  // largest box, as a search's buffers soon have).
  double unpack = 0.0;
  vtkShapeSimPreparedShape scratch;
  for (const auto& row : rows)
  {
    std::string error;
    vtkShapeSimShapeIndexRows::Unpack(index, row, scratch, &error);
    vtkShapeSimDescriptorMatching::DecodePending(scratch);
  }
  {
    for (size_t r = 0; r < rows.size(); ++r)
    {
      std::string error;
      const double t0 = ThreadSeconds();
      vtkShapeSimShapeIndexRows::Unpack(index, rows[r], scratch, &error);
      unpack += ThreadSeconds() - t0;
    }
  }
  std::vector<size_t> order(shapes.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::mt19937_64 random(seed);
  std::shuffle(order.begin(), order.end(), random);
  order.resize(std::min(order.size(), static_cast<size_t>(queries)));

  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  matcher->SetAllowReflection(reflection == "mirrors");
  matcher->SetPoseCriterion(criterion == "nve" ? vtkShapeSimDescriptorMatcher::VolumeError
                                               : vtkShapeSimDescriptorMatcher::OutsideFractions);
  matcher->SetRefinePose(refine != "none");
  matcher->SetRefineTranslation(refine == "all");
  if (width > 0)
  {
    vtkShapeSimDescriptorMatching::SetPassWidth(width);
  }
  std::FILE* file = out.empty() ? nullptr : std::fopen(out.c_str(), "w");
  if (!out.empty() && !file)
  {
    std::cerr << out << ": cannot write\n";
    return 2;
  }
  double compare = 0.0, rerank = 0.0;
  long long pairs = 0, tried = 0, differ = 0;
  // The re-rank as the search runs it: each entry unpacked into one reused
  // shape (format 4: the tiles with inside codes; the rest decoded by the
  // score where it reads them), then compared; its result against the
  // Compare of the fully decoded entry, bit for bit.
  for (int repeat = 0; repeat < repeats; ++repeat)
  {
    for (size_t q : order)
    {
      for (size_t e = 0; e < shapes.size(); ++e)
      {
        const double t0 = ThreadSeconds();
        const vtkShapeSimMatchResult r =
          vtkShapeSimDescriptorMatching::Compare(matcher, shapes[q], shapes[e]);
        const double t1 = ThreadSeconds();
        compare += t1 - t0;
        std::string error;
        if (!vtkShapeSimShapeIndexRows::Unpack(index, rows[e], scratch, &error))
        {
          std::cerr << path << ": " << error << "\n";
          return 2;
        }
        const vtkShapeSimMatchResult lazy =
          vtkShapeSimDescriptorMatching::Compare(matcher, shapes[q], scratch);
        if (!vtkShapeSimShapeIndexRows::CheckPending(rows[e], scratch, &error))
        {
          std::cerr << path << ": " << error << "\n";
          return 2;
        }
        rerank += ThreadSeconds() - t1;
        differ +=
          std::memcmp(&lazy.NVE, &r.NVE, sizeof(double)) != 0 ||
          std::memcmp(&lazy.NVEAB, &r.NVEAB, sizeof(double)) != 0 ||
          std::memcmp(&lazy.NVEBA, &r.NVEBA, sizeof(double)) != 0 ||
          std::memcmp(&lazy.SymmetricDifference, &r.SymmetricDifference, sizeof(double)) != 0 ||
          std::memcmp(lazy.Transform, r.Transform, sizeof(r.Transform)) != 0 ||
          lazy.CandidatesTried != r.CandidatesTried || lazy.Reflected != r.Reflected;
        ++pairs;
        tried += r.CandidatesTried;
        if (file && repeat == 0)
        {
          std::fprintf(file,
            "%zu %zu %a %a %a %a %d %d",
            q,
            e,
            r.NVE,
            r.NVEAB,
            r.NVEBA,
            r.SymmetricDifference,
            r.CandidatesTried,
            r.Reflected ? 1 : 0);
          for (double v : r.Transform)
          {
            std::fprintf(file, " %a", v);
          }
          std::fprintf(file, "\n");
        }
      }
    }
  }
  if (file && std::fclose(file) != 0)
  {
    std::cerr << out << ": cannot write\n";
    return 2;
  }
  std::printf("%zu entries (resolution %d, format %d), %zu queries (%s), %lld Compares: Unpack "
              "%.3f ms per entry, Compare %.3f ms per pair, re-rank (Unpack + Compare into one "
              "reused shape) %.3f ms per pair, %lld of them not bit for bit the Compare of the "
              "decoded entry (%.1f poses tried; criterion %s, refine %s, %d lanes), this "
              "thread's CPU; load %s\n",
    shapes.size(),
    index->GetResolution(),
    index->GetFileFormatVersion(),
    order.size(),
    reflection.c_str(),
    pairs,
    1e3 * unpack / static_cast<double>(shapes.size()),
    1e3 * compare / static_cast<double>(pairs),
    1e3 * rerank / static_cast<double>(pairs),
    differ,
    static_cast<double>(tried) / static_cast<double>(pairs),
    criterion.c_str(),
    refine.c_str(),
    vtkShapeSimDescriptorMatching::GetPassWidth(),
    Load().c_str());
  return 0;
}
