// shapesim search: the shapes of an index most like a query, ordered by
// normalised volume error. The query is described once; each entry then
// costs the flips as index permutations, a refinement on a voxel sample and
// one histogram pass, entries scored in parallel. Several index files (or a
// sharded index) are one collection; under mpirun each rank scores its
// shards and rank 0 merges the per-rank top k (MpiSupport.h).
#include "CollectionSupport.h"
#include "MpiSupport.h"

#include "vtkMatrix4x4.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimContactSheet.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimIndexScan.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <numeric>
#include <sstream>
#include <type_traits>

namespace shapesim
{
namespace
{
struct SearchOptions
{
  CommonOptions Common;
  std::string Query;
  std::vector<std::string> Indexes; // index files, or shard sets by name
  std::string OutputDirectory;
  int K = 10;
  int Resolution = 0;
  bool AllowReflection = false;
  std::string Refine = "rigid";
};

// One scored entry: the ranking is by NVE, ties by position in the
// concatenation of the index files (what one process's stable sort gives),
// so merging per-rank lists reproduces a single process exactly.
struct Candidate
{
  vtkShapeSimDescriptorMatcher::Result Result;
  unsigned long long Shard = 0;
  unsigned long long Entry = 0;
  std::string Path;
};
static_assert(std::is_trivially_copyable<vtkShapeSimDescriptorMatcher::Result>::value,
  "results travel between ranks as bytes");

bool Before(const Candidate& a, const Candidate& b)
{
  if (a.Result.NVE != b.Result.NVE)
  {
    return a.Result.NVE < b.Result.NVE;
  }
  return a.Shard != b.Shard ? a.Shard < b.Shard : a.Entry < b.Entry;
}

std::string Pack(const std::vector<Candidate>& candidates)
{
  std::string bytes;
  for (const Candidate& c : candidates)
  {
    const unsigned long long size = c.Path.size();
    bytes.append(reinterpret_cast<const char*>(&c.Result), sizeof(c.Result));
    bytes.append(reinterpret_cast<const char*>(&c.Shard), sizeof(c.Shard));
    bytes.append(reinterpret_cast<const char*>(&c.Entry), sizeof(c.Entry));
    bytes.append(reinterpret_cast<const char*>(&size), sizeof(size));
    bytes.append(c.Path);
  }
  return bytes;
}

void Unpack(const std::string& bytes, std::vector<Candidate>& candidates)
{
  for (size_t at = 0; at < bytes.size();)
  {
    Candidate c;
    unsigned long long size = 0;
    std::memcpy(&c.Result, bytes.data() + at, sizeof(c.Result));
    at += sizeof(c.Result);
    std::memcpy(&c.Shard, bytes.data() + at, sizeof(c.Shard));
    at += sizeof(c.Shard);
    std::memcpy(&c.Entry, bytes.data() + at, sizeof(c.Entry));
    at += sizeof(c.Entry);
    std::memcpy(&size, bytes.data() + at, sizeof(size));
    at += sizeof(size);
    c.Path = bytes.substr(at, static_cast<size_t>(size));
    at += static_cast<size_t>(size);
    candidates.push_back(std::move(c));
  }
}

int RunSearch(const SearchOptions& options, CLI::App* sub)
{
  const auto start = Clock::now();
  // Several index files are shards of one collection. Every rank opens all
  // of them (their meta only) so all agree on the lattice; under mpirun
  // rank r then reads shards r, r + P, ... and scores their entries.
  std::vector<std::string> indexFiles;
  std::vector<vtkSmartPointer<vtkShapeSimShapeIndex>> indexes;
  int resolution = 0, bins = 0;
  mpi::Collectively(
    [&]
    {
      indexFiles = ExpandIndexFiles(options.Indexes);
      for (const std::string& file : indexFiles)
      {
        auto index = vtkSmartPointer<vtkShapeSimShapeIndex>::New();
        if (!index->Open(file, false))
        {
          throw InputError(file, index->GetErrorMessage());
        }
        if (indexes.empty())
        {
          resolution = index->GetResolution();
          bins = index->GetNumberOfBins();
          if (sub->count("--resolution") && options.Resolution != resolution)
          {
            throw InputError(file,
              "index was built at resolution " + std::to_string(resolution) + ", not " +
                std::to_string(options.Resolution));
          }
        }
        else if (index->GetResolution() != resolution || index->GetNumberOfBins() != bins)
        {
          throw InputError(file,
            "built at resolution " + std::to_string(index->GetResolution()) + " with " +
              std::to_string(index->GetNumberOfBins()) + " bins, unlike " + indexFiles[0] + " (" +
              std::to_string(resolution) + ", " + std::to_string(bins) +
              "): shards of one search must share the lattice");
        }
        indexes.push_back(index);
      }
      if (!options.OutputDirectory.empty() && std::filesystem::exists(options.OutputDirectory) &&
          !std::filesystem::is_empty(options.OutputDirectory))
      {
        throw UsageError(
          options.OutputDirectory + " exists and is not empty; --out needs a new folder");
      }
      // A read-only or missing target fails now, not after the work.
      if (!options.OutputDirectory.empty() && mpi::IsRoot())
      {
        CheckOutputFolder(options.OutputDirectory);
      }
    });

  const double openSeconds = SecondsSince(start);

  // The query is described once: under mpirun every rank computes a piece
  // of it and all join the pieces (the same bytes as one process).
  const auto describing = Clock::now();
  const Described query = DescribeMeshOnAllRanks(options.Query, resolution, bins);
  const double querySeconds = SecondsSince(describing);

  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  matcher->SetAllowReflection(options.AllowReflection);
  matcher->SetRefinePose(options.Refine != "none");
  matcher->SetRefineTranslation(options.Refine == "rigid");

  // Each rank streams its shards: entries are decoded a batch at a time into
  // per-thread buffers and scored at once (vtkShapeSimIndexScan), so memory
  // does not grow with the index.
  const auto scoring = Clock::now();
  std::vector<Candidate> mine;
  long long shardAt = 0;
  mpi::Collectively(
    [&]
    {
      vtkNew<vtkShapeSimIndexScan> scan;
      std::vector<vtkShapeSimIndexScan::Hit> hits;
      for (size_t s : mpi::MyShare(indexFiles.size()))
      {
        shardAt = static_cast<long long>(s);
        if (!scan->Scan(indexes[s], matcher, *query.Shape, hits))
        {
          throw InputError(indexFiles[s], scan->GetErrorMessage());
        }
        for (size_t e = 0; e < hits.size(); ++e)
        {
          Candidate candidate;
          candidate.Shard = s;
          candidate.Entry = e;
          candidate.Path = hits[e].Path;
          candidate.Result = hits[e].Result;
          mine.push_back(std::move(candidate));
        }
      }
    },
    &shardAt);
  size_t total = 0;
  for (const std::string& count : mpi::AllGather(std::to_string(mine.size())))
  {
    total += std::stoull(count);
  }
  if (total == 0)
  {
    throw InputError(options.Indexes.front(), "index has no shapes");
  }
  const size_t k = std::min(total, static_cast<size_t>(std::max(1, options.K)));
  // Each rank's top k, merged on rank 0.
  std::stable_sort(mine.begin(), mine.end(), Before);
  mine.resize(std::min(mine.size(), k));
  std::vector<Candidate> ranked;
  for (const std::string& part : mpi::Gather(Pack(mine)))
  {
    Unpack(part, ranked);
  }
  std::stable_sort(ranked.begin(), ranked.end(), Before);
  ranked.resize(std::min(ranked.size(), k));
  const double scoreSeconds = SecondsSince(scoring);
  // Rank 0 reports and writes; the others wait for it, so all exit alike.
  mpi::Collectively(
    [&]
    {
      if (!mpi::IsRoot())
      {
        return;
      }
      nlohmann::json list = nlohmann::json::array();
      for (size_t r = 0; r < ranked.size(); ++r)
      {
        const auto& result = ranked[r].Result;
        list.push_back({ { "file", ranked[r].Path },
          { "nve", result.NVE },
          { "nve_ab", result.NVEAB },
          { "nve_ba", result.NVEBA },
          { "rank", r + 1 },
          { "symmetric_difference", result.SymmetricDifference },
          { "scale", result.Scale },
          { "reflected", result.Reflected },
          { "transform", MatrixJson(result.Transform) } });
      }
      nlohmann::json report;
      report["query"] = options.Query;
      report["index"] = options.Indexes.size() == 1 ? nlohmann::json(options.Indexes[0])
                                                    : nlohmann::json(options.Indexes);
      if (indexFiles.size() > 1)
      {
        report["shards"] = indexFiles;
      }
      report["entries"] = total;
      report["k"] = k;
      report["resolution"] = resolution;
      report["allow_reflection"] = options.AllowReflection;
      report["results"] = list;
      if (!query.Notes.empty())
      {
        report["query_notes"] = query.Notes;
      }
      report["timings"] = { { "open_seconds", openSeconds },
        { "query_seconds", querySeconds },
        { "scan_seconds", scoreSeconds },
        { "ms_per_entry", 1000.0 * scoreSeconds / static_cast<double>(total) },
        { "ranks", mpi::Size() },
        { "threads_per_rank", vtkSMPTools::GetEstimatedNumberOfThreads() },
        { "total_seconds", SecondsSince(start) } };

      std::unique_ptr<OutputFolder> folder;
      if (!options.OutputDirectory.empty())
      {
        namespace fs = std::filesystem;
        // Written and checked into a temporary folder that takes the place
        // of --out only when every file is whole.
        folder = std::make_unique<OutputFolder>(options.OutputDirectory);
        {
          std::ostringstream csv;
          csv << std::setprecision(10) << "rank,file,nve,nve_ab,nve_ba,symmetric_difference\n";
          for (const auto& item : list)
          {
            csv << item["rank"] << "," << item["file"].get<std::string>() << "," << item["nve"]
                << "," << item["nve_ab"] << "," << item["nve_ba"] << ","
                << item["symmetric_difference"] << "\n";
          }
          folder->Write("results.csv", csv.str());
        }
        // The contact sheet: query and results in the query's frame (each
        // result moved by the inverse of its transform, scaled to the query).
        vtkNew<vtkShapeSimContactSheet> sheet;
        sheet->AddInputData(query.Surface);
        sheet->SetCaption(0,
          vtkShapeSimContactSheet::QueryCaption(fs::path(options.Query).filename().string())
            .c_str());
        nlohmann::json missing = nlohmann::json::array();
        int tile = 1;
        for (size_t r = 0; r < ranked.size(); ++r)
        {
          const std::string& file = ranked[r].Path;
          vtkSmartPointer<vtkPolyData> surface;
          try
          {
            surface = LoadValidatedSurface(file).Surface;
          }
          catch (const std::exception& error)
          {
            missing.push_back(file);
            Log(options.Common, std::string("results.png: left out ") + error.what());
            continue;
          }
          vtkNew<vtkMatrix4x4> toQuery;
          toQuery->DeepCopy(ranked[r].Result.Transform);
          toQuery->Invert();
          vtkNew<vtkTransform> transform;
          transform->SetMatrix(toQuery);
          vtkNew<vtkTransformPolyDataFilter> mover;
          mover->SetInputData(surface);
          mover->SetTransform(transform);
          mover->Update();
          sheet->AddInputData(mover->GetOutput());
          const std::string name = fs::path(file).parent_path().filename().string() + "/" +
                                   fs::path(file).filename().string();
          sheet->SetCaption(tile++,
            vtkShapeSimContactSheet::ResultCaption(
              static_cast<int>(r + 1), name, ranked[r].Result.NVE)
              .c_str());
        }
        sheet->SetTitle(("search: " + fs::path(options.Query).filename().string() + " in " +
                         fs::path(options.Indexes.front()).filename().string() + " (" +
                         std::to_string(total) + " shapes)")
                          .c_str());
        vtkNew<vtkShapeSimErrorObserver> errors;
        errors->ObserveErrorsOf(sheet);
        sheet->Update();
        if (sheet->GetErrorCode() != 0 || errors->HasErrors())
        {
          throw InternalError("results.png: " + errors->GetFirstError());
        }
        folder->Write("results.png",
          PngBytes(
            sheet->GetOutput(), (fs::path(options.OutputDirectory) / "results.png").string()));
        if (!missing.empty())
        {
          report["picture_missing"] = missing;
        }
        folder->Write("results.json", JsonText(report) + "\n");
        report["out"] = options.OutputDirectory;
      }

      std::ostringstream text;
      if (options.Common.Json)
      {
        text << JsonText(report) << "\n";
      }
      else
      {
        for (const auto& item : list)
        {
          text << std::setw(3) << item["rank"].get<int>() << "  " << std::fixed
               << std::setprecision(3) << std::setw(9) << item["nve"].get<double>() << "  "
               << item["file"].get<std::string>() << "\n";
        }
      }
      if (folder)
      {
        folder->Commit();
      }
      std::cout << text.str() << std::flush;
    });
  return ExitCode::Success;
}
}

Command RegisterSearchCommand(CLI::App& app)
{
  auto options = std::make_shared<SearchOptions>();
  CLI::App* sub = app.add_subcommand("search", "The shapes of an index most like a query");
  sub->add_option("query", options->Query, "Query mesh")->required();
  sub
    ->add_option("--index",
      options->Indexes,
      "Index built by `shapesim index` (repeat for several; a sharded index by its name, "
      "e.g. bones.db for bones-1-of-4.db ...): all are searched as one collection")
    ->required();
  sub->add_option("-k", options->K, "Number of results")
    ->capture_default_str()
    ->check(CLI::PositiveNumber);
  sub->add_option("--out",
    options->OutputDirectory,
    "New folder for results.json, results.csv and results.png (query and top-k rendered)");
  sub->add_option(
    "--resolution", options->Resolution, "Refuse the index unless it was built at this resolution");
  sub->add_flag("--allow-reflection", options->AllowReflection, "Let mirror images match");
  sub
    ->add_option("--refine",
      options->Refine,
      "Pose refinement after the flip search: rigid (rotation and shift), rotation, or none")
    ->capture_default_str()
    ->check(CLI::IsMember({ "rigid", "rotation", "none" }));
  AddCommonOptions(sub, options->Common);
  AddStrictOption(sub);
  return { sub, [options, sub] { return RunSearch(*options, sub); } };
}
}
