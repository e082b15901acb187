// shapesim search: the shapes of an index most like a query, ordered by
// normalised volume error. The query is described once; each entry then
// costs the flips as index permutations, a refinement on a voxel sample and
// one histogram pass, entries scored in parallel. Several index files (or a
// sharded index) are one collection; under mpirun each rank scores its
// shards and the per-rank top k are merged (vtkShapeSimIndexSearch).
#include "CollectionSupport.h"
#include "MpiSupport.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkMatrix4x4.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimContactSheet.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimIndexSearch.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"

#include <filesystem>
#include <iomanip>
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

// The column `name` of the results as a number.
double Value(vtkTable* results, const char* name, vtkIdType row)
{
  return vtkDataArray::SafeDownCast(results->GetColumnByName(name))->GetTuple1(row);
}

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
  std::vector<std::string> queryNotes;
  std::istringstream notes(describer->GetStatusTable()->GetValueByName(0, "notes").ToString());
  for (std::string note; std::getline(notes, note);)
  {
    queryNotes.push_back(note);
  }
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
      auto* notes =
        vtkStringArray::SafeDownCast(results->GetFieldData()->GetAbstractArray("Notes"));
      for (vtkIdType n = 0; notes && n < notes->GetNumberOfValues(); ++n)
      {
        Log(options.Common, "note: " + notes->GetValue(n));
      }
      auto* paths = vtkStringArray::SafeDownCast(results->GetColumnByName("path"));
      auto* transforms = vtkDataArray::SafeDownCast(results->GetColumnByName("transform"));
      nlohmann::json list = nlohmann::json::array();
      for (vtkIdType r = 0; r < results->GetNumberOfRows(); ++r)
      {
        list.push_back({ { "file", paths->GetValue(r) },
          { "nve", Value(results, "nve", r) },
          { "nve_ab", Value(results, "nve_ab", r) },
          { "nve_ba", Value(results, "nve_ba", r) },
          { "rank", r + 1 },
          { "symmetric_difference", Value(results, "symmetric_difference", r) },
          { "scale", Value(results, "scale", r) },
          { "reflected", Value(results, "reflected", r) != 0 },
          { "transform", MatrixJson(transforms->GetTuple(r)) } });
      }
      std::vector<std::string> indexFiles;
      for (int s = 0; s < index->GetNumberOfShards(); ++s)
      {
        indexFiles.emplace_back(index->GetShardFileName(s));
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
        sheet->AddInputData(querySurface);
        sheet->SetCaption(0,
          vtkShapeSimContactSheet::QueryCaption(fs::path(options.Query).filename().string())
            .c_str());
        nlohmann::json missing = nlohmann::json::array();
        int tile = 1;
        for (vtkIdType r = 0; r < results->GetNumberOfRows(); ++r)
        {
          const std::string file = paths->GetValue(r);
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
          toQuery->DeepCopy(transforms->GetTuple(r));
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
              static_cast<int>(r + 1), name, Value(results, "nve", r))
              .c_str());
        }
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
