// shapesim index: describe shapes once and store the descriptors in one
// SQLite file, incrementally (files whose content hash is unchanged are
// skipped), in one transaction: a bad file leaves the index as it was.
// With --shards S the index is S files, an entry in the shard its key hashes
// to; under mpirun rank r writes shards r, r + P, ..., the files to describe
// are dealt to the ranks by cost (their descriptors sent to the shard's rank),
// and a bad file on any rank leaves every shard as it was (MpiSupport.h).
#include "CollectionSupport.h"
#include "MpiSupport.h"

#include "vtkShapeSimShapeIndex.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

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
  // A failure below must leave no trace: roll back every shard, and remove
  // the new ones.
  auto abandon = [&]()
  {
    for (Shard& shard : shards)
    {
      if (shard.Index->IsOpen())
      {
        shard.Index->Rollback();
        shard.Index->Close();
      }
      if (!shard.Existed)
      {
        std::error_code ignored;
        std::filesystem::remove(shard.Path, ignored);
      }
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
          else if (!index->Create(shard.Path, options.Resolution, options.Bins))
          {
            throw InputError(shard.Path, index->GetErrorMessage());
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
  double describeSeconds = 0.0;
  long long at = 0;
  std::unique_ptr<ProgressBar> progress;
  try
  {
    // 1. Each rank checks its shards' files: unchanged ones are done; the
    // others (with their hash, or why it could not be read) are pending.
    nlohmann::json mine = nlohmann::json::array();
    mpi::Collectively(
      [&]
      {
        for (size_t i : work)
        {
          std::string error;
          const std::string hash = vtkShapeSimShapeIndex::HashFile(files[i], &error);
          const std::string stored =
            hash.empty() ? std::string()
                         : shards[owned[ShardOfKey(keys[i], count)]].Index->FindHash(keys[i]);
          if (!hash.empty() && stored == hash)
          {
            unchanged.push_back({ i, files[i] });
            continue;
          }
          mine.push_back({ i, hash, error, stored.empty() });
        }
      });
    struct Pending
    {
      size_t Position;
      std::string Hash, Error;
      bool New;
    };
    std::vector<Pending> pending;
    for (const std::string& text : mpi::AllGather(mine.dump()))
    {
      for (const auto& item : nlohmann::json::parse(text))
      {
        pending.push_back({ item[0].get<size_t>(),
          item[1].get<std::string>(),
          item[2].get<std::string>(),
          item[3].get<bool>() });
      }
    }
    std::sort(pending.begin(),
      pending.end(),
      [](const Pending& a, const Pending& b) { return a.Position < b.Position; });

    // 2. The pending files are described where it balances the work (dealt
    // by cost, largest first, as the matrix does), not by the rank that owns
    // their shard: a hash split of few files is uneven. In rounds, in input
    // order, so descriptors in flight stay few and the first bad file in input
    // order is the one reported.
    std::vector<double> costs(pending.size());
    for (size_t p = 0; p < pending.size(); ++p)
    {
      std::error_code error;
      const auto size = std::filesystem::file_size(files[pending[p].Position], error);
      costs[p] = (error ? 0.0 : static_cast<double>(size)) + 300e3;
    }
    const std::vector<int> describer = mpi::DealByCost(costs);
    progress = std::make_unique<ProgressBar>(options.Common,
      "indexing",
      static_cast<size_t>(std::count(describer.begin(), describer.end(), mpi::Rank())));
    const size_t round = 16 * static_cast<size_t>(mpi::Size());
    for (size_t first = 0; first < pending.size(); first += round)
    {
      const size_t last = std::min(pending.size(), first + round);
      // [position, descriptor bytes] of the files this rank described.
      std::vector<std::pair<size_t, std::string>> described;
      mpi::Collectively(
        [&]
        {
          for (size_t p = first; p < last; ++p)
          {
            if (describer[p] != mpi::Rank())
            {
              continue;
            }
            const Pending& item = pending[p];
            const std::string& file = files[item.Position];
            at = static_cast<long long>(item.Position);
            if (item.Hash.empty())
            {
              throw InputError(file, item.Error);
            }
            try
            {
              const auto describing = Clock::now();
              Described shape = DescribeMesh(file, resolution, bins);
              describeSeconds += SecondsSince(describing);
              described.emplace_back(item.Position,
                mpi::Size() > 1 ? mpi::SerializeImage(shape.Descriptor) : std::string());
              if (mpi::Size() == 1)
              {
                // One process: store it at once, no copy.
                Shard& shard = shards[owned[ShardOfKey(keys[item.Position], count)]];
                vtkShapeSimShapeIndex::Entry entry{
                  file, keys[item.Position], item.Hash, shape.Descriptor
                };
                if (!shard.Index->Put(entry))
                {
                  throw InternalError(
                    shard.Path + ": cannot store " + file + ": " + shard.Index->GetErrorMessage());
                }
                (item.New ? added : updated).push_back({ item.Position, file });
              }
            }
            catch (const InputError& bad)
            {
              if (!options.SkipBad)
              {
                throw;
              }
              skipped.push_back({ item.Position, { { "file", file }, { "error", bad.what() } } });
              Log(options.Common, std::string("skipped: ") + bad.what());
            }
            progress->Step(file);
          }
        },
        &at);
      if (mpi::Size() == 1)
      {
        continue;
      }
      // Every rank's descriptors of this round; each rank stores those of its
      // shards, in input order.
      std::string packed;
      for (const auto& [position, bytes] : described)
      {
        const uint64_t header[2] = { position, bytes.size() };
        packed.append(reinterpret_cast<const char*>(header), sizeof(header));
        packed.append(bytes);
      }
      std::map<size_t, std::string> arrived;
      for (const std::string& part : mpi::AllGather(packed))
      {
        for (size_t offset = 0; offset + 2 * sizeof(uint64_t) <= part.size();)
        {
          uint64_t header[2];
          std::memcpy(header, part.data() + offset, sizeof(header));
          offset += sizeof(header);
          if (owned.count(ShardOfKey(keys[header[0]], count)))
          {
            arrived[header[0]] = part.substr(offset, header[1]);
          }
          offset += header[1];
        }
      }
      mpi::Collectively(
        [&]
        {
          for (size_t p = first; p < last; ++p)
          {
            const Pending& item = pending[p];
            auto found = arrived.find(item.Position);
            if (found == arrived.end())
            {
              continue; // another rank's shard, or skipped
            }
            const std::string& file = files[item.Position];
            Shard& shard = shards[owned[ShardOfKey(keys[item.Position], count)]];
            vtkSmartPointer<vtkImageData> descriptor = mpi::DeserializeImage(found->second);
            if (!descriptor)
            {
              throw InternalError(file + ": its descriptor did not arrive intact from its rank");
            }
            vtkShapeSimShapeIndex::Entry entry{ file, keys[item.Position], item.Hash, descriptor };
            if (!shard.Index->Put(entry))
            {
              throw InternalError(
                shard.Path + ": cannot store " + file + ": " + shard.Index->GetErrorMessage());
            }
            (item.New ? added : updated).push_back({ item.Position, file });
          }
        });
    }
    progress->Done();
    // Each shard commits alone: a shard that cannot commit after another did
    // is reported, not undone (SQLite commits one file atomically).
    mpi::Collectively(
      [&]
      {
        for (Shard& shard : shards)
        {
          if (!shard.Index->Commit())
          {
            throw InternalError(shard.Path + ": cannot commit: " + shard.Index->GetErrorMessage());
          }
        }
      });
  }
  catch (...)
  {
    if (progress)
    {
      progress->Done();
    }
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
      double seconds = 0.0;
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
  sub->add_flag("--skip-bad",
    options->SkipBad,
    "Index the readable files and list the others in the JSON (default: stop at the first)");
  AddCommonOptions(sub, options->Common);
  return { sub, [options, sub] { return RunIndex(*options, sub); } };
}
}
