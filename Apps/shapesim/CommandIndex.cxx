// shapesim index: describe shapes once and store the descriptors in one
// SQLite file, incrementally (files whose content hash is unchanged are
// skipped), in one transaction: a bad file leaves the index as it was. Every
// changed file is read and validated before any is described
// (ValidateFiles), so a bad file stops the command in seconds.
// With --shards S the index is S files, an entry in the shard its key hashes
// to; under mpirun rank r describes the files of shards r, r + P, ... and a
// bad file on any rank leaves every shard as it was (MpiSupport.h).
#include "CollectionSupport.h"
#include "MpiSupport.h"

#include "vtkShapeSimShapeIndex.h"

#include <cstdint>
#include <cstring>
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
  bool ResolutionGiven = false;
  int Bins = 200;
  bool SkipBad = false;
  int Shards = 1;
  double Wait = 600.0;
};

// The files of the index named by -o: one file, or the S shards of
// `--shards S` (an existing set keeps its count; another count is refused).
std::vector<std::string> IndexFilesToWrite(const IndexOptions& options, bool shardsGiven)
{
  const bool single = std::filesystem::exists(options.Output);
  const int existing = single ? 0 : FindShardCount(options.Output);
  int count = existing > 0 ? existing : 1;
  if (shardsGiven)
  {
    if (options.Shards < 1)
    {
      throw UsageError("--shards must be at least 1");
    }
    if (single && options.Shards > 1)
    {
      throw InputError(options.Output,
        "is an index of one file; --shards " + std::to_string(options.Shards) +
          " needs a new index name");
    }
    if (existing > 0 && existing != options.Shards)
    {
      throw InputError(options.Output,
        "is an index of " + std::to_string(existing) + " shards (" +
          ShardPath(options.Output, 0, existing) + " ...), not " + std::to_string(options.Shards) +
          ": give --shards " + std::to_string(existing) + " or a new index name");
    }
    count = options.Shards;
  }
  if (existing == 0 && count == 1)
  {
    return { options.Output };
  }
  std::vector<std::string> paths;
  for (int s = 0; s < count; ++s)
  {
    paths.push_back(ShardPath(options.Output, s, count));
  }
  return paths;
}

// A shard this rank writes.
struct Shard
{
  std::string Path;
  vtkSmartPointer<vtkShapeSimShapeIndex> Index;
  bool Existed = false;
};

int RunIndex(IndexOptions& options, CLI::App* sub)
{
  const auto start = Clock::now();
  options.ResolutionGiven = sub->count("--resolution") > 0;
  if (options.Bins < 1 || options.Bins > 254)
  {
    throw UsageError("--bins must be between 1 and 254");
  }
  std::vector<std::string> files, paths;
  mpi::Collectively(
    [&]
    {
      files = ExpandInputs(options.Inputs);
      paths = IndexFilesToWrite(options, sub->count("--shards") > 0);
    });
  const int count = static_cast<int>(paths.size());

  // Under mpirun rank r writes shards r, r + P, ... (all of them alone).
  std::vector<Shard> shards;
  std::map<int, size_t> owned; // shard number -> position in `shards`
  for (size_t s : mpi::MyShare(paths.size()))
  {
    owned[static_cast<int>(s)] = shards.size();
    shards.push_back({ paths[s],
      vtkSmartPointer<vtkShapeSimShapeIndex>::New(),
      std::filesystem::exists(paths[s]) });
  }
  // A failure below must leave no trace: roll back every shard (a new one
  // lives in a temporary file until its commit, which closing removes; the
  // name itself may be another process's index by now, so it is never
  // removed here).
  auto abandon = [&]()
  {
    for (Shard& shard : shards)
    {
      shard.Index->Rollback();
      shard.Index->Close();
    }
  };

  int resolution = options.Resolution, bins = options.Bins;
  try
  {
    mpi::Collectively(
      [&]
      {
        for (Shard& shard : shards)
        {
          vtkShapeSimShapeIndex* index = shard.Index;
          // A writer waits this long for another writer of the same file.
          index->SetLockTimeout(options.Wait);
          if (!shard.Existed && !index->Create(shard.Path, options.Resolution, options.Bins))
          {
            // Another process may have created it since: then add to it.
            if (!std::filesystem::exists(shard.Path))
            {
              throw InputError(shard.Path, index->GetErrorMessage());
            }
            shard.Existed = true;
          }
          if (shard.Existed)
          {
            if (!index->Open(shard.Path, true))
            {
              throw InputError(shard.Path, index->GetErrorMessage());
            }
            if (options.ResolutionGiven && index->GetResolution() != options.Resolution)
            {
              throw InputError(shard.Path,
                "index was built at resolution " + std::to_string(index->GetResolution()) +
                  ", not " + std::to_string(options.Resolution) + ": use another index file");
            }
            if (sub->count("--bins") && index->GetNumberOfBins() != options.Bins)
            {
              throw InputError(shard.Path,
                "index was built with " + std::to_string(index->GetNumberOfBins()) + " bins, not " +
                  std::to_string(options.Bins));
            }
          }
          if (!index->Begin())
          {
            throw InputError(shard.Path, "cannot write: " + index->GetErrorMessage());
          }
        }
      });
    // Every shard of one index has one lattice.
    std::string mine;
    for (const auto& [number, position] : owned)
    {
      const int lattice[3] = {
        number, shards[position].Index->GetResolution(), shards[position].Index->GetNumberOfBins()
      };
      mine.append(reinterpret_cast<const char*>(lattice), sizeof(lattice));
    }
    std::map<int, std::pair<int, int>> lattices;
    for (const std::string& part : mpi::AllGather(mine))
    {
      for (size_t at = 0; at + 3 * sizeof(int) <= part.size(); at += 3 * sizeof(int))
      {
        int lattice[3];
        std::memcpy(lattice, part.data() + at, sizeof(lattice));
        lattices[lattice[0]] = { lattice[1], lattice[2] };
      }
    }
    resolution = lattices.begin()->second.first;
    bins = lattices.begin()->second.second;
    for (const auto& [number, lattice] : lattices)
    {
      if (lattice != lattices.begin()->second)
      {
        throw InputError(paths[number],
          "shard built at resolution " + std::to_string(lattice.first) + " with " +
            std::to_string(lattice.second) + " bins, unlike " + paths[0] + " (" +
            std::to_string(resolution) + ", " + std::to_string(bins) + ")");
      }
    }
  }
  catch (...)
  {
    abandon();
    throw;
  }

  // The files of this rank's shards, in input order: a file's shard is
  // fixed by its key, so an unchanged file is found where it was put.
  std::vector<std::string> keys(files.size());
  std::vector<size_t> work;
  for (size_t i = 0; i < files.size(); ++i)
  {
    keys[i] = CanonicalKey(files[i]);
    if (owned.count(ShardOfKey(keys[i], count)))
    {
      work.push_back(i);
    }
  }

  // Lists of [input position, item], merged on rank 0 in input order.
  nlohmann::json added = nlohmann::json::array(), updated = nlohmann::json::array(),
                 unchanged = nlohmann::json::array(), skipped = nlohmann::json::array();
  double describeSeconds = 0.0, validateSeconds = 0.0;
  long long at = 0;
  try
  {
    // Unchanged files (same content hash as stored) are neither validated
    // nor described.
    std::vector<size_t> changed;
    std::map<size_t, std::pair<std::string, std::string>> hashes; // new, stored
    mpi::Collectively(
      [&]
      {
        for (size_t i : work)
        {
          at = static_cast<long long>(i);
          const std::string& file = files[i];
          Shard& shard = shards[owned[ShardOfKey(keys[i], count)]];
          std::string error;
          const std::string hash = vtkShapeSimShapeIndex::HashFile(file, &error);
          if (hash.empty())
          {
            throw InputError(file, error);
          }
          const std::string stored = shard.Index->FindHash(keys[i]);
          if (stored == hash)
          {
            unchanged.push_back({ i, file });
            continue;
          }
          changed.push_back(i);
          hashes[i] = { hash, stored };
        }
      },
      &at);
    // Every changed file is read and validated before any is described: a
    // bad one (on any rank) stops the job in seconds, not after describing
    // the files before it.
    ValidatedFiles validated = ValidateFiles(options.Common, files, changed, options.SkipBad);
    validateSeconds = validated.Seconds;
    std::vector<size_t> good;
    for (size_t i : changed)
    {
      if (validated.IsSkipped(i))
      {
        const auto& item = *std::find_if(validated.Skipped.begin(),
          validated.Skipped.end(),
          [i](const ValidatedFiles::SkippedFile& s) { return s.Position == i; });
        skipped.push_back({ i, { { "file", item.File }, { "error", item.Error } } });
      }
      else
      {
        good.push_back(i);
      }
    }
    ProgressBar progress(options.Common, "indexing", good.size());
    struct EndLine // ends a terminal's progress line however the loop ends
    {
      ProgressBar& Bar;
      ~EndLine() { Bar.Done(); }
    } endLine{ progress };
    mpi::Collectively(
      [&]
      {
        for (size_t i : good)
        {
          at = static_cast<long long>(i); // the first bad file in input order wins
          const std::string& file = files[i];
          Shard& shard = shards[owned[ShardOfKey(keys[i], count)]];
          try
          {
            const auto describing = Clock::now();
            Described described = DescribeValidated(validated, i, resolution, bins);
            describeSeconds += SecondsSince(describing);
            vtkShapeSimShapeIndex::Entry entry{
              file, keys[i], hashes[i].first, described.Descriptor
            };
            if (!shard.Index->Put(entry))
            {
              throw InternalError(
                shard.Path + ": cannot store " + file + ": " + shard.Index->GetErrorMessage());
            }
            (hashes[i].second.empty() ? added : updated).push_back({ i, file });
          }
          catch (const InputError& bad)
          {
            if (!options.SkipBad)
            {
              throw;
            }
            skipped.push_back({ i, { { "file", file }, { "error", bad.what() } } });
            Log(options.Common, std::string("skipped: ") + bad.what());
          }
          progress.Step(file);
        }
      },
      &at);
    // Each shard commits alone: a shard that cannot commit after another did
    // is reported, not undone (SQLite commits one file atomically).
    mpi::Collectively(
      [&]
      {
        for (Shard& shard : shards)
        {
          if (!shard.Index->Commit())
          {
            throw InputError(shard.Path, "cannot commit: " + shard.Index->GetErrorMessage());
          }
        }
      });
  }
  catch (...)
  {
    abandon();
    throw;
  }

  long long entries = 0;
  for (Shard& shard : shards)
  {
    entries += shard.Index->GetNumberOfEntries();
    shard.Index->Close();
  }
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
