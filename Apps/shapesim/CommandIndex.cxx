// shapesim index: describe shapes once and store the descriptors in one
// SQLite file, incrementally (files whose content hash is unchanged are
// skipped), in one transaction: a bad file leaves the index as it was.
#include "CollectionSupport.h"

#include "vtkShapeSimShapeIndex.h"

#include <filesystem>

namespace shapesim
{
namespace
{
struct IndexOptions
{
  CommonOptions Common;
  std::vector<std::string> Inputs;
  std::string Output;
  int Resolution = DefaultCollectionResolution;
  bool ResolutionGiven = false;
  int Bins = 200;
  bool SkipBad = false;
};

int RunIndex(IndexOptions& options, CLI::App* sub)
{
  const auto start = Clock::now();
  options.ResolutionGiven = sub->count("--resolution") > 0;
  if (options.Bins < 1 || options.Bins > 254)
  {
    throw UsageError("--bins must be between 1 and 254");
  }
  const std::vector<std::string> files = ExpandInputs(options.Inputs);

  vtkNew<vtkShapeSimShapeIndex> index;
  const bool existed = std::filesystem::exists(options.Output);
  if (existed)
  {
    if (!index->Open(options.Output, true))
    {
      throw InputError(options.Output, index->GetErrorMessage());
    }
    if (options.ResolutionGiven && index->GetResolution() != options.Resolution)
    {
      throw InputError(options.Output,
        "index was built at resolution " + std::to_string(index->GetResolution()) + ", not " +
          std::to_string(options.Resolution) + ": use another index file");
    }
    if (sub->count("--bins") && index->GetNumberOfBins() != options.Bins)
    {
      throw InputError(options.Output,
        "index was built with " + std::to_string(index->GetNumberOfBins()) + " bins, not " +
          std::to_string(options.Bins));
    }
  }
  else if (!index->Create(options.Output, options.Resolution, options.Bins))
  {
    throw InputError(options.Output, index->GetErrorMessage());
  }
  const int resolution = index->GetResolution(), bins = index->GetNumberOfBins();

  // A failure below must leave no trace: roll back, and remove a new file.
  auto abandon = [&]()
  {
    index->Rollback();
    index->Close();
    if (!existed)
    {
      std::error_code ignored;
      std::filesystem::remove(options.Output, ignored);
    }
  };
  if (!index->Begin())
  {
    const std::string message = index->GetErrorMessage();
    abandon();
    throw InputError(options.Output, "cannot write: " + message);
  }

  nlohmann::json added = nlohmann::json::array(), updated = nlohmann::json::array(),
                 unchanged = nlohmann::json::array(), skipped = nlohmann::json::array();
  double describeSeconds = 0.0;
  ProgressBar progress(options.Common, "indexing", files.size());
  try
  {
    for (const std::string& file : files)
    {
      std::string error;
      const std::string hash = vtkShapeSimShapeIndex::HashFile(file, &error);
      if (hash.empty())
      {
        throw InputError(file, error);
      }
      const std::string key = CanonicalKey(file);
      const std::string stored = index->FindHash(key);
      if (stored == hash)
      {
        unchanged.push_back(file);
        progress.Step(file);
        continue;
      }
      try
      {
        const auto describing = Clock::now();
        Described described = DescribeMesh(file, resolution, bins);
        describeSeconds += SecondsSince(describing);
        vtkShapeSimShapeIndex::Entry entry{ file, key, hash, described.Descriptor };
        if (!index->Put(entry))
        {
          throw InternalError(
            options.Output + ": cannot store " + file + ": " + index->GetErrorMessage());
        }
        (stored.empty() ? added : updated).push_back(file);
      }
      catch (const InputError& bad)
      {
        if (!options.SkipBad)
        {
          throw;
        }
        skipped.push_back({ { "file", file }, { "error", bad.what() } });
        Log(options.Common, std::string("skipped: ") + bad.what());
      }
      progress.Step(file);
    }
    progress.Done();
    if (!index->Commit())
    {
      throw InternalError(options.Output + ": cannot commit: " + index->GetErrorMessage());
    }
  }
  catch (...)
  {
    progress.Done();
    abandon();
    throw;
  }

  nlohmann::json report;
  report["index"] = options.Output;
  report["resolution"] = resolution;
  report["bins"] = bins;
  report["format_version"] = vtkShapeSimShapeIndex::FormatVersion;
  report["added"] = added;
  report["updated"] = updated;
  report["unchanged"] = unchanged;
  report["skipped"] = skipped;
  report["entries"] = index->GetNumberOfEntries();
  const size_t described = added.size() + updated.size();
  report["timings"] = { { "total_seconds", SecondsSince(start) },
    { "describe_seconds", describeSeconds },
    { "seconds_per_shape", described ? describeSeconds / described : 0.0 } };
  index->Close();
  report["bytes"] = std::filesystem::file_size(options.Output);
  if (options.Common.Json)
  {
    PrintJson(report);
  }
  else
  {
    std::cout << options.Output << ": " << report["entries"] << " shapes (" << added.size()
              << " added, " << updated.size() << " updated, " << unchanged.size() << " unchanged, "
              << skipped.size() << " skipped)\n";
  }
  return ExitCode::Success;
}
}

Command RegisterIndexCommand(CLI::App& app)
{
  auto options = std::make_shared<IndexOptions>();
  CLI::App* sub =
    app.add_subcommand("index", "Describe shapes once and store them in a SQLite index for search");
  sub->add_option("inputs", options->Inputs, "Mesh files, or folders searched for meshes")
    ->required();
  sub->add_option("-o,--output", options->Output, "Index file (created, or added to)")->required();
  sub
    ->add_option("--resolution",
      options->Resolution,
      "Lattice voxels per cbrt(volume) of each shape (fixed when the index is created)")
    ->capture_default_str()
    ->check(CLI::Range(4, 1024));
  sub->add_option("--bins", options->Bins, "Histogram bins (at most 254)")->capture_default_str();
  sub->add_flag("--skip-bad",
    options->SkipBad,
    "Index the readable files and list the others in the JSON (default: stop at the first)");
  AddCommonOptions(sub, options->Common);
  return { sub, [options, sub] { return RunIndex(*options, sub); } };
}
}
