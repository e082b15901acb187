// shapesim search: the shapes of an index most like a query, ordered by
// normalised volume error. The query is described once; each entry then
// costs the flips as index permutations, a refinement on a voxel sample and
// one histogram pass, entries scored in parallel. Several index files (or a
// sharded index) are one collection; under mpirun each rank scores its
// shards and the per-rank top k are merged (vtkShapeSimIndexSearch).
#include "CollectionSupport.h"
#include "MpiSupport.h"
#include "SharedReports.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkPolyData.h"
#include "vtkShapeSimContactSheet.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimIndexSearch.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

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
  bool Exhaustive = false;
  int Shortlist = 0;
  MatcherOptions Matcher;
};

int RunSearch(const SearchOptions& options, CLI::App* sub)
{
  const auto start = Clock::now();
  // Several index files are shards of one collection. Every rank opens all
  // of them (their meta only) so all agree on the lattice; under mpirun
  // rank r then scans shards r, r + P, ... (vtkShapeSimIndexSearch).
  vtkNew<vtkShapeSimShardedIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  for (const std::string& name : options.Indexes)
  {
    index->AddFileName(name.c_str());
  }
  index->SetRequiredResolution(sub->count("--resolution") ? options.Resolution : 0);
  mpi::Collectively(
    [&]
    {
      if (!index->OpenForReading())
      {
        ThrowFailure(index->GetErrorCode(), indexErrors->GetLastError(), "");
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
  const int resolution = index->GetResolution();
  const double openSeconds = SecondsSince(start);

  // The query is described once: under mpirun every rank computes a piece
  // of it and all join the pieces (the same bytes as one process).
  const auto describing = Clock::now();
  vtkNew<vtkShapeSimCollectionDescriber> describer;
  ConfigureDescriber(describer, { options.Query }, resolution, index->GetNumberOfBins(), false);
  describer->ShareEachFileOn();
  describer->KeepSurfacesOn();
  mpi::Collectively([&] { RunAlgorithm(describer); });
  vtkImageData* query = vtkImageData::SafeDownCast(describer->GetOutput()->GetBlock(0));
  vtkPolyData* querySurface = vtkPolyData::SafeDownCast(describer->GetSurfaces()->GetBlock(0));
  const std::vector<std::string> queryNotes =
    Lines(describer->GetStatusTable()->GetValueByName(0, "notes").ToString());
  const double querySeconds = SecondsSince(describing);

  // The embedding pre-filter's shortlist (or every entry) scored; the
  // per-rank top k merged.
  const auto scoring = Clock::now();
  vtkNew<vtkShapeSimIndexSearch> search;
  search->SetIndex(index);
  search->SetController(mpi::Controller());
  search->SetNumberOfResults(options.K);
  search->SetExhaustive(options.Exhaustive);
  search->SetShortlistSize(options.Shortlist);
  ConfigureMatcher(search->GetMatcher(), options.Matcher);
  search->SetInputData(query);
  mpi::Collectively([&] { RunAlgorithm(search); });
  vtkTable* results = search->GetOutput();
  const size_t total = static_cast<size_t>(
    vtkDataArray::SafeDownCast(results->GetFieldData()->GetArray("NumberOfEntries"))->GetTuple1(0));
  const double scoreSeconds = SecondsSince(scoring);
  // Rank 0 reports and writes; the others wait for it, so all exit alike.
  mpi::Collectively(
    [&]
    {
      if (!mpi::IsRoot())
      {
        return;
      }
      LogValues(options.Common,
        "note: ",
        vtkStringArray::SafeDownCast(results->GetFieldData()->GetAbstractArray("Notes")));
      const nlohmann::json list = SearchResultsJson(results);
      const std::vector<std::string> indexFiles = ShardFileNames(index);
      nlohmann::json report;
      report["query"] = options.Query;
      report["index"] = options.Indexes.size() == 1 ? nlohmann::json(options.Indexes[0])
                                                    : nlohmann::json(options.Indexes);
      if (indexFiles.size() > 1)
      {
        report["shards"] = indexFiles;
      }
      report["entries"] = total;
      report["k"] = results->GetNumberOfRows();
      report["resolution"] = resolution;
      report["allow_reflection"] = options.Matcher.AllowReflection;
      report["results"] = list;
      if (!queryNotes.empty())
      {
        report["query_notes"] = queryNotes;
      }
      report["timings"] = { { "open_seconds", openSeconds },
        { "query_seconds", querySeconds },
        { "scan_seconds", scoreSeconds },
        { "ms_per_entry", 1000.0 * scoreSeconds / static_cast<double>(total) },
        { "total_seconds", SecondsSince(start) } };
      AddParallelTimings(report["timings"]);

      // Written and checked into a temporary folder that takes the place of
      // --out only when every file is whole.
      std::unique_ptr<OutputFolder> folder;
      if (!options.OutputDirectory.empty())
      {
        namespace fs = std::filesystem;
        folder = std::make_unique<OutputFolder>(options.OutputDirectory);
        folder->Write("results.csv", SearchResultsCsv(list));
        // Query and results in the query's frame (vtkShapeSimContactSheet).
        vtkNew<vtkShapeSimContactSheet> sheet;
        vtkNew<vtkShapeSimSurfaceLoader> loader;
        ConfigureValidator(loader->GetValidator());
        vtkNew<vtkStringArray> missing, reasons;
        sheet->SetSearchResults(
          querySurface, options.Query.c_str(), results, loader, missing, reasons);
        LogValues(options.Common, "results.png: left out ", reasons);
        sheet->SetTitle(("search: " + fs::path(options.Query).filename().string() + " in " +
                         fs::path(options.Indexes.front()).filename().string() + " (" +
                         std::to_string(total) + " shapes)")
                          .c_str());
        // A sheet that cannot be drawn is ours to fix, whatever its code.
        vtkNew<vtkShapeSimErrorObserver> errors;
        errors->ObserveErrorsOf(sheet);
        sheet->Update();
        if (sheet->GetErrorCode() != 0 || errors->HasErrors())
        {
          ThrowFailure(vtkShapeSimErrorCode::InternalFailure,
            errors->GetFirstError(),
            std::string(),
            "results.png: ");
        }
        folder->Write("results.png",
          PngBytes(
            sheet->GetOutput(), (fs::path(options.OutputDirectory) / "results.png").string()));
        if (missing->GetNumberOfValues() > 0)
        {
          report["picture_missing"] = StringsJson(missing);
        }
        folder->Write("results.json", JsonText(report) + "\n");
        report["out"] = options.OutputDirectory;
      }
      const std::string text =
        options.Common.Json ? JsonText(report) + "\n" : SearchResultsText(list);
      if (folder)
      {
        folder->Commit();
      }
      std::cout << text << std::flush;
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
  sub->add_flag("--exhaustive",
    options->Exhaustive,
    "Score every entry (default: only the embedding pre-filter's shortlist of each shard)");
  sub
    ->add_option("--shortlist",
      options->Shortlist,
      "Entries per shard the pre-filter passes to the exact score (default: 1000, or 100 k if "
      "more)")
    ->check(CLI::PositiveNumber);
  AddMatcherOptions(sub, options->Matcher);
  AddCommonOptions(sub, options->Common);
  AddStrictOption(sub);
  return { sub, [options, sub] { return RunSearch(*options, sub); } };
}
}
