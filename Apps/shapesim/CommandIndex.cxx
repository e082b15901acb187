// shapesim index: describe shapes once and store the descriptors in one
// SQLite file, incrementally (files whose content hash is unchanged are
// skipped), in one transaction: a bad file leaves the index as it was. Every
// changed file is read and validated before any is described
// (vtkShapeSimCollectionDescriber), so a bad file stops the command in seconds.
// With --shards S the index is S files, an entry in the shard its key hashes
// to; under mpirun rank r describes the files of shards r, r + P, ... and a
// bad file on any rank leaves every shard as it was (MpiSupport.h).
#include "CollectionSupport.h"
#include "MpiSupport.h"

#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <cstdint>
#include <filesystem>
#include <map>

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
  int Bins = 200;
  bool SkipBad = false;
  int Shards = 1;
  double Wait = 600.0;
};

int RunIndex(IndexOptions& options, CLI::App* sub)
{
  const auto start = Clock::now();
  if (options.Bins < 1 || options.Bins > 254)
  {
    throw UsageError("--bins must be between 1 and 254");
  }
  // The index's shards (under mpirun rank r writes shards r, r + P, ...,
  // vtkShapeSimShardedIndex); a failure below leaves every shard as it was.
  vtkNew<vtkShapeSimShardedIndex> index;
  index->SetController(mpi::Controller());
  index->AddFileName(options.Output.c_str());
  index->SetRequestedNumberOfShards(sub->count("--shards") ? options.Shards : 0);
  index->SetLockTimeout(options.Wait);
  index->SetRequiredResolution(sub->count("--resolution") ? options.Resolution : 0);
  index->SetRequiredNumberOfBins(sub->count("--bins") ? options.Bins : 0);
  std::vector<std::string> files;
  mpi::Collectively(
    [&]
    {
      files = ExpandInputs(options.Inputs);
      if (!index->OpenForWriting(options.Resolution, options.Bins))
      {
        throw InputError(std::string(), index->GetErrorMessage());
      }
    });
  const int count = index->GetNumberOfShards();
  const int resolution = index->GetResolution(), bins = index->GetNumberOfBins();

  // Lists of [input position, item], merged on rank 0 in input order.
  nlohmann::json added = nlohmann::json::array(), updated = nlohmann::json::array(),
                 unchanged = nlohmann::json::array(), skipped = nlohmann::json::array();
  double describeSeconds = 0.0, validateSeconds = 0.0;
  try
  {
    // The files of this rank's shards against their stored content hashes
    // (vtkShapeSimShardedIndex::FindChanges): unchanged ones are neither
    // validated nor described.
    vtkNew<vtkStringArray> names;
    for (const std::string& file : files)
      names->InsertNextValue(file);
    vtkNew<vtkTable> changes;
    long long at = 0;
    mpi::Collectively(
      [&]
      {
        if (!index->FindChanges(names, changes))
        {
          at = index->GetFailedFile();
          throw InputError(std::string(), index->GetErrorMessage());
        }
      },
      &at);
    auto* change = vtkIntArray::SafeDownCast(changes->GetColumnByName("change"));
    // Every changed file is read and validated before any is described
    // (vtkShapeSimCollectionDescriber, by the rank of its shard): a bad one
    // (on any rank) stops the job in seconds.
    vtkNew<vtkShapeSimCollectionDescriber> describer;
    ConfigureDescriber(describer, files, resolution, bins, options.SkipBad);
    vtkNew<vtkIntArray> owners;
    owners->SetNumberOfValues(static_cast<vtkIdType>(files.size()));
    for (vtkIdType i = 0; i < owners->GetNumberOfValues(); ++i)
    {
      const int kind = change->GetValue(i);
      const bool changed =
        kind == vtkShapeSimShardedIndex::Added || kind == vtkShapeSimShardedIndex::Updated;
      owners->SetValue(i, changed ? mpi::Rank() : -1);
    }
    describer->SetOwners(owners);
    describer->SetGatherDescriptors(false);
    RunDescriber(options.Common, describer, "indexing", true);
    vtkTable* status = describer->GetStatusTable();
    validateSeconds = status->GetFieldData()->GetArray("ValidateSeconds")->GetTuple1(0);
    mpi::Collectively(
      [&]
      {
        if (!index->PutChanges(changes, describer->GetOutput(), status))
        {
          at = index->GetFailedFile();
          throw InternalError(index->GetErrorMessage());
        }
      },
      &at);
    for (size_t i = 0; i < files.size(); ++i)
    {
      const auto row = static_cast<vtkIdType>(i);
      switch (change->GetValue(row))
      {
        case vtkShapeSimShardedIndex::Unchanged:
          unchanged.push_back({ i, files[i] });
          break;
        case vtkShapeSimShardedIndex::Skipped:
          skipped.push_back({ i,
            { { "file", files[i] },
              { "error", changes->GetValueByName(row, "error").ToString() } } });
          break;
        case vtkShapeSimShardedIndex::Added:
        case vtkShapeSimShardedIndex::Updated:
          describeSeconds += status->GetValueByName(row, "describe_seconds").ToDouble();
          (change->GetValue(row) == vtkShapeSimShardedIndex::Added ? added : updated)
            .push_back({ i, files[i] });
          break;
        default:
          break;
      }
    }
    // Each shard commits alone: a shard that cannot commit after another did
    // is reported, not undone (SQLite commits one file atomically).
    mpi::Collectively(
      [&]
      {
        if (!index->Commit())
        {
          throw InputError(std::string(), index->GetErrorMessage());
        }
      });
  }
  catch (...)
  {
    index->Close();
    throw;
  }
  const long long entries = index->GetNumberOfLocalEntries();
  index->Close();
  const nlohmann::json part = { { "added", added },
    { "updated", updated },
    { "unchanged", unchanged },
    { "skipped", skipped },
    { "entries", entries },
    { "validate_seconds", validateSeconds },
    { "describe_seconds", describeSeconds } };
  const std::vector<std::string> parts = mpi::Gather(part.dump());

  // Rank 0 reports; the others wait for it, so all exit alike.
  mpi::Collectively(
    [&]
    {
      if (!mpi::IsRoot())
      {
        return;
      }
      std::map<std::string, std::vector<std::pair<size_t, nlohmann::json>>> lists;
      long long total = 0;
      double seconds = 0.0, validating = 0.0;
      for (const std::string& text : parts)
      {
        const nlohmann::json rank = nlohmann::json::parse(text);
        for (const char* list : { "added", "updated", "unchanged", "skipped" })
        {
          for (const auto& item : rank[list])
          {
            lists[list].emplace_back(item[0].get<size_t>(), item[1]);
          }
        }
        total += rank["entries"].get<long long>();
        seconds += rank["describe_seconds"].get<double>();
        validating += rank["validate_seconds"].get<double>();
      }
      std::vector<std::string> paths;
      for (int s = 0; s < count; ++s)
      {
        paths.emplace_back(index->GetShardFileName(s));
      }
      nlohmann::json report;
      report["index"] = options.Output;
      if (count > 1)
      {
        report["shards"] = paths;
      }
      report["resolution"] = resolution;
      report["bins"] = bins;
      report["format_version"] = vtkShapeSimShapeIndex::FormatVersion;
      for (const char* list : { "added", "updated", "unchanged", "skipped" })
      {
        auto& items = lists[list];
        std::stable_sort(items.begin(),
          items.end(),
          [](const auto& a, const auto& b) { return a.first < b.first; });
        report[list] = nlohmann::json::array();
        for (const auto& item : items)
        {
          report[list].push_back(item.second);
        }
      }
      report["entries"] = total;
      const size_t described = report["added"].size() + report["updated"].size();
      report["timings"] = { { "total_seconds", SecondsSince(start) },
        { "validate_seconds", validating },
        { "describe_seconds", seconds },
        { "seconds_per_shape", described ? seconds / described : 0.0 },
        { "ranks", mpi::Size() } };
      std::uintmax_t bytes = 0;
      for (const std::string& path : paths)
      {
        bytes += std::filesystem::file_size(path);
      }
      report["bytes"] = bytes;
      if (options.Common.Json)
      {
        PrintJson(report);
      }
      else
      {
        std::cout << options.Output << ": " << total << " shapes";
        if (count > 1)
        {
          std::cout << " in " << count << " shards";
        }
        std::cout << " (" << report["added"].size() << " added, " << report["updated"].size()
                  << " updated, " << report["unchanged"].size() << " unchanged, "
                  << report["skipped"].size() << " skipped)\n";
      }
    });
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
  sub
    ->add_option("--shards",
      options->Shards,
      "Split a new index into S SQLite files: -o bones.db gives bones-1-of-S.db ... "
      "bones-S-of-S.db, an entry in the shard its path hashes to (an existing set keeps its "
      "count); under mpirun each rank writes shards r, r + P, ...")
    ->check(CLI::PositiveNumber);
  sub
    ->add_option("--wait",
      options->Wait,
      "Seconds to wait for another process writing the same index before giving up")
    ->capture_default_str()
    ->check(CLI::Range(0.0, 7.0 * 86400.0));
  sub->add_flag("--skip-bad",
    options->SkipBad,
    "Index the usable files and name the others on stderr and in the JSON (default: stop at "
    "the first; every file is read and validated before any is described)");
  AddCommonOptions(sub, options->Common);
  AddStrictOption(sub);
  return { sub, [options, sub] { return RunIndex(*options, sub); } };
}
}
