// shapesim search: the shapes of an index most like a query, ordered by
// normalised volume error. The query is described once; each entry then
// costs the flips as index permutations, a refinement on a voxel sample and
// one histogram pass, entries scored in parallel. Several index files (or a
// sharded index) are one collection; under mpirun each rank scores its
// shards and the per-rank top k are merged (vtkShapeSimIndexSearch).
#include "CollectionSupport.h"
#include "MpiSupport.h"
#include "SharedReports.h"

#include "vtkImageData.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkShapeSimIndexSearch.h"
#include "vtkShapeSimShardedIndex.h"

#include <iostream>
#include <memory>

namespace shapesim
{
namespace
{
int RunSearch(const SearchOptions& options, CLI::App* sub)
{
  const auto start = Clock::now();
  // Several index files are shards of one collection. Every rank opens all
  // of them (their meta only) so all agree on the lattice; under mpirun
  // rank r then scans shards r, r + P, ... (vtkShapeSimIndexSearch).
  vtkNew<vtkShapeSimShardedIndex> index;
  const CollectiveIndexCalls collectively(index); // on every rank
  for (const std::string& name : options.Indexes)
  {
    index->AddFileName(name.c_str());
  }
  index->SetRequiredResolution(sub->count("--resolution") ? options.Resolution : 0);
  collectively([&] { return index->OpenForReading() != 0; });
  // A read-only or missing target fails now, not after the work.
  mpi::Collectively(
    [&]
    {
      if (!options.OutputDirectory.empty())
      {
        CheckNewOutputFolder(options.OutputDirectory, mpi::IsRoot());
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
  const nlohmann::json timings = { { "open_seconds", openSeconds },
    { "query_seconds", querySeconds },
    { "scan_seconds", SecondsSince(scoring) } };
  // Rank 0 reports and writes; the others wait for it, so all exit alike.
  mpi::OnRoot(
    [&]
    {
      std::unique_ptr<OutputFolder> folder; // --out, written whole or not at all
      const std::string text = SearchReport(options, search, describer, timings, start, folder);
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
