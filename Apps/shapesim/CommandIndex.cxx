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
#include "SharedOptions.h"
#include "SharedReports.h"

#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkStringArray.h"
#include "vtkTable.h"

#include <iostream>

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
  CheckBins(options.Bins);
  // The index's shards (under mpirun rank r writes shards r, r + P, ...,
  // vtkShapeSimShardedIndex); a failure below leaves every shard as it was.
  vtkNew<vtkShapeSimShardedIndex> index;
  const CollectiveIndexCalls collectively(index); // on every rank

  index->SetController(mpi::Controller());
  index->AddFileName(options.Output.c_str());
  index->SetRequestedNumberOfShards(sub->count("--shards") ? options.Shards : 0);
  index->SetLockTimeout(options.Wait);
  index->SetRequiredResolution(sub->count("--resolution") ? options.Resolution : 0);
  index->SetRequiredNumberOfBins(sub->count("--bins") ? options.Bins : 0);
  std::vector<std::string> files;
  collectively(
    [&]
    {
      files = ExpandInputs(options.Inputs);
      return index->OpenForWriting(options.Resolution, options.Bins);
    });
  const int resolution = index->GetResolution(), bins = index->GetNumberOfBins();

  double validateSeconds = 0.0;
  vtkNew<vtkTable> changes;
  try
  {
    // The files of this rank's shards against their stored content hashes
    // (vtkShapeSimShardedIndex::FindChanges): unchanged ones are neither
    // validated nor described.
    vtkNew<vtkStringArray> names;
    for (const std::string& file : files)
      names->InsertNextValue(file);
    collectively([&] { return index->FindChanges(names, changes); }, true);
    // Every changed file is read and validated before any is described
    // (vtkShapeSimCollectionDescriber, by the rank of its shard): a bad one
    // (on any rank) stops the job in seconds.
    vtkNew<vtkShapeSimCollectionDescriber> describer;
    ConfigureDescriber(describer, files, resolution, bins, options.SkipBad);
    vtkNew<vtkIntArray> owners;
    OwnersOfChanges(changes, owners);
    describer->SetOwners(owners);
    describer->SetGatherDescriptors(false);
    RunDescriber(options.Common, describer, "indexing", true);
    vtkTable* status = describer->GetStatusTable();
    validateSeconds = status->GetFieldData()->GetArray("ValidateSeconds")->GetTuple1(0);
    collectively([&] { return index->PutChanges(changes, describer->GetOutput(), status); }, true);
    // The describing time of this rank's files travels with their rows.
    AddDescribeSeconds(changes, status);
    // Each shard commits alone: a shard that cannot commit after another did
    // is reported, not undone (SQLite commits one file atomically).
    collectively([&] { return index->Commit(); });
    // What became of every file, on every rank (ShareChanges).
    collectively([&] { return index->ShareChanges(changes); });
  }
  catch (...)
  {
    index->Close();
    throw;
  }
  const long long total = index->GetNumberOfEntries();
  index->Close();
  const double validating = mpi::Sum(validateSeconds);

  // Rank 0 reports; the others wait for it, so all exit alike.
  mpi::OnRoot(
    [&]
    {
      const nlohmann::json report =
        IndexReportJson(index, options.Output, changes, files, total, validating, start);
      std::cout << (options.Common.Json ? JsonText(report) + "\n" : IndexReportText(report))
                << std::flush;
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
  AddLatticeOptions(sub,
    options->Resolution,
    options->Bins,
    "Lattice voxels per cbrt(volume) of each shape (fixed when the index is created)");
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
