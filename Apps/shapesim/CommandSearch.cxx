// shapesim search: the shapes of an index most like a query, ordered by
// normalised volume error. The query is described once; each entry then
// costs the flips as index permutations, a refinement on a voxel sample and
// one histogram pass, entries scored in parallel.
#include "CollectionSupport.h"

#include "vtkMatrix4x4.h"
#include "vtkPNGWriter.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimContactSheet.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numeric>

namespace shapesim
{
namespace
{
struct SearchOptions
{
  CommonOptions Common;
  std::string Query;
  std::string Index;
  std::string OutputDirectory;
  int K = 10;
  int Resolution = 0;
  bool AllowReflection = false;
  std::string Refine = "rigid";
};

int RunSearch(const SearchOptions& options, CLI::App* sub)
{
  const auto start = Clock::now();
  vtkNew<vtkShapeSimShapeIndex> index;
  if (!index->Open(options.Index, false))
  {
    throw InputError(options.Index, index->GetErrorMessage());
  }
  if (sub->count("--resolution") && options.Resolution != index->GetResolution())
  {
    throw InputError(options.Index,
      "index was built at resolution " + std::to_string(index->GetResolution()) + ", not " +
        std::to_string(options.Resolution));
  }
  if (!options.OutputDirectory.empty() && std::filesystem::exists(options.OutputDirectory) &&
      !std::filesystem::is_empty(options.OutputDirectory))
  {
    throw UsageError(
      options.OutputDirectory + " exists and is not empty; --out needs a new folder");
  }

  std::vector<vtkShapeSimShapeIndex::Entry> entries;
  if (!index->ReadEntries(entries))
  {
    throw InputError(options.Index, index->GetErrorMessage());
  }
  if (entries.empty())
  {
    throw InputError(options.Index, "index has no shapes");
  }
  std::vector<std::shared_ptr<const vtkShapeSimDescriptorMatcher::Shape>> shapes(entries.size());
  std::vector<std::string> problems(entries.size());
  vtkSMPTools::For(0,
    static_cast<vtkIdType>(entries.size()),
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType e = begin; e < end; ++e)
      {
        shapes[e] = vtkShapeSimDescriptorMatcher::Prepare(entries[e].Descriptor, &problems[e]);
        entries[e].Descriptor = nullptr; // the prepared shape holds what is needed
      }
    });
  for (size_t e = 0; e < entries.size(); ++e)
  {
    if (!shapes[e])
    {
      throw InputError(options.Index, "corrupt entry " + entries[e].Path + ": " + problems[e]);
    }
  }
  const double loadSeconds = SecondsSince(start);

  const auto describing = Clock::now();
  Described query = DescribeMesh(options.Query, index->GetResolution(), index->GetNumberOfBins());
  const double querySeconds = SecondsSince(describing);

  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  matcher->SetAllowReflection(options.AllowReflection);
  matcher->SetRefinePose(options.Refine != "none");
  matcher->SetRefineTranslation(options.Refine == "rigid");
  const auto scoring = Clock::now();
  const auto results = ScoreAll(matcher, { query.Shape }, shapes);
  const double scoreSeconds = SecondsSince(scoring);

  std::vector<size_t> order(entries.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(),
    order.end(),
    [&](size_t a, size_t b) { return results[a].NVE < results[b].NVE; });
  const size_t k = std::min(order.size(), static_cast<size_t>(std::max(1, options.K)));

  nlohmann::json list = nlohmann::json::array();
  for (size_t r = 0; r < k; ++r)
  {
    const auto& result = results[order[r]];
    list.push_back({ { "file", entries[order[r]].Path },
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
  report["index"] = options.Index;
  report["entries"] = entries.size();
  report["k"] = k;
  report["resolution"] = index->GetResolution();
  report["allow_reflection"] = options.AllowReflection;
  report["results"] = list;
  if (!query.Notes.empty())
  {
    report["query_notes"] = query.Notes;
  }
  report["timings"] = { { "load_seconds", loadSeconds },
    { "query_seconds", querySeconds },
    { "score_seconds", scoreSeconds },
    { "ms_per_entry", 1000.0 * (loadSeconds + scoreSeconds) / static_cast<double>(entries.size()) },
    { "total_seconds", SecondsSince(start) } };

  if (!options.OutputDirectory.empty())
  {
    namespace fs = std::filesystem;
    const fs::path target(options.OutputDirectory);
    const fs::path temporary = target.string() + ".partial";
    fs::remove_all(temporary);
    fs::create_directories(temporary);
    {
      std::ofstream csv(temporary / "results.csv");
      csv << std::setprecision(10) << "rank,file,nve,nve_ab,nve_ba,symmetric_difference\n";
      for (const auto& item : list)
      {
        csv << item["rank"] << "," << item["file"].get<std::string>() << "," << item["nve"] << ","
            << item["nve_ab"] << "," << item["nve_ba"] << "," << item["symmetric_difference"]
            << "\n";
      }
    }
    // The contact sheet: query and results in the query's frame (each
    // result moved by the inverse of its transform, scaled to the query).
    vtkNew<vtkShapeSimContactSheet> sheet;
    sheet->AddInputData(query.Surface);
    sheet->SetCaption(0,
      vtkShapeSimContactSheet::QueryCaption(fs::path(options.Query).filename().string()).c_str());
    nlohmann::json missing = nlohmann::json::array();
    int tile = 1;
    for (size_t r = 0; r < k; ++r)
    {
      const std::string& file = entries[order[r]].Path;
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
      toQuery->DeepCopy(results[order[r]].Transform);
      toQuery->Invert();
      vtkNew<vtkTransform> transform;
      transform->SetMatrix(toQuery);
      vtkNew<vtkTransformPolyDataFilter> mover;
      mover->SetInputData(surface);
      mover->SetTransform(transform);
      mover->Update();
      sheet->AddInputData(mover->GetOutput());
      const std::string name =
        fs::path(file).parent_path().filename().string() + "/" + fs::path(file).filename().string();
      sheet->SetCaption(tile++,
        vtkShapeSimContactSheet::ResultCaption(static_cast<int>(r + 1), name, results[order[r]].NVE)
          .c_str());
    }
    sheet->SetTitle(("search: " + fs::path(options.Query).filename().string() + " in " +
                     fs::path(options.Index).filename().string() + " (" +
                     std::to_string(entries.size()) + " shapes)")
                      .c_str());
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(sheet);
    sheet->Update();
    if (sheet->GetErrorCode() != 0 || errors->HasErrors())
    {
      fs::remove_all(temporary);
      throw InternalError("results.png: " + errors->GetFirstError());
    }
    vtkNew<vtkPNGWriter> writer;
    writer->SetFileName((temporary / "results.png").string().c_str());
    writer->SetInputData(sheet->GetOutput());
    writer->Write();
    if (writer->GetErrorCode() != 0)
    {
      fs::remove_all(temporary);
      throw InternalError("cannot write results.png in " + temporary.string());
    }
    if (!missing.empty())
    {
      report["picture_missing"] = missing;
    }
    {
      std::ofstream json(temporary / "results.json");
      json << report.dump(2) << "\n";
    }
    std::error_code ignored;
    fs::remove(target, ignored); // an empty folder may be there
    fs::rename(temporary, target);
    report["out"] = options.OutputDirectory;
  }

  if (options.Common.Json)
  {
    PrintJson(report);
  }
  else
  {
    for (const auto& item : list)
    {
      std::cout << std::setw(3) << item["rank"].get<int>() << "  " << std::fixed
                << std::setprecision(3) << std::setw(9) << item["nve"].get<double>() << "  "
                << item["file"].get<std::string>() << "\n";
    }
  }
  return ExitCode::Success;
}
}

Command RegisterSearchCommand(CLI::App& app)
{
  auto options = std::make_shared<SearchOptions>();
  CLI::App* sub = app.add_subcommand("search", "The shapes of an index most like a query");
  sub->add_option("query", options->Query, "Query mesh")->required();
  sub->add_option("--index", options->Index, "Index built by `shapesim index`")->required();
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
  return { sub, [options, sub] { return RunSearch(*options, sub); } };
}
}
