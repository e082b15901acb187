// Measures what Documentation/scaling.md extrapolates from, on the shared
// bones, by running the shapesim program itself (whole process, as a user
// would):
//  - `shapesim index`: bytes per shape on disk, seconds to describe a shape;
//  - the prepared descriptors of that index: memory per shape in a rank;
//  - `shapesim search`: per-entry cost of a query (load + score), and the
//    scoring part alone, over a few queries;
//  - `shapesim matrix` under 1 and more MPI ranks (and threads per rank):
//    wall time, speed-up, efficiency, peak memory of the largest process,
//    and whether every run's CSV is byte-identical to the first.
// The machine's load average is printed beside each run: the cores are
// shared. Not a ctest test (speed is measured here, never asserted).
//
//   bin/BenchmarkScaling [--resolutions 32,64] [--configs 1x2,1x1,2x1] [--repeats 1]
//                        [--data DIR] [--out DIR] [--json FILE]
// A config RxT is R ranks (R > 1 under mpirun) with T vtkSMPTools threads each.
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeIndexRows.h"

#include "vtkImageData.h"
#include "vtkNew.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace
{
namespace fs = std::filesystem;

struct Run
{
  int ExitCode = -1;
  double Seconds = 0.0;
  double MaxRssMiB = 0.0; // largest process of the run (mpirun waits for its ranks)
  std::string Stdout;
  std::string Stderr;
  std::string LoadBefore, LoadAfter;
};

std::string ReadAll(const fs::path& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string LoadAverage()
{
  std::string text = ReadAll("/proc/loadavg");
  std::istringstream fields(text);
  std::string one, five, fifteen;
  fields >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

// Runs argv with extra environment variables; stdout and stderr into files.
Run Execute(const std::vector<std::string>& args,
  const std::vector<std::string>& extraEnv,
  const fs::path& scratch)
{
  Run run;
  const fs::path out = scratch / "run.stdout", err = scratch / "run.stderr";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> environment;
  for (char** e = environ; *e; ++e)
  {
    environment.emplace_back(*e);
  }
  environment.insert(environment.end(), extraEnv.begin(), extraEnv.end());
  std::vector<char*> argvPointers, envPointers;
  for (const auto& a : args)
    argvPointers.push_back(const_cast<char*>(a.c_str()));
  argvPointers.push_back(nullptr);
  for (const auto& e : environment)
    envPointers.push_back(const_cast<char*>(e.c_str()));
  envPointers.push_back(nullptr);

  run.LoadBefore = LoadAverage();
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  if (posix_spawnp(
        &pid, args[0].c_str(), &actions, nullptr, argvPointers.data(), envPointers.data()) != 0)
  {
    posix_spawn_file_actions_destroy(&actions);
    run.Stderr = "cannot start " + args[0];
    return run;
  }
  int status = 0;
  struct rusage usage;
  wait4(pid, &status, 0, &usage);
  run.Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.LoadAfter = LoadAverage();
  posix_spawn_file_actions_destroy(&actions);
  run.ExitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.MaxRssMiB = static_cast<double>(usage.ru_maxrss) / 1024.0;
  run.Stdout = ReadAll(out);
  run.Stderr = ReadAll(err);
  return run;
}

nlohmann::json ParseJson(const Run& run, const std::string& what)
{
  if (run.ExitCode != 0)
  {
    throw std::runtime_error(
      what + " failed (exit " + std::to_string(run.ExitCode) + "): " + run.Stderr);
  }
  return nlohmann::json::parse(run.Stdout);
}

std::vector<std::string> Split(const std::string& list)
{
  std::vector<std::string> items;
  std::stringstream stream(list);
  for (std::string item; std::getline(stream, item, ',');)
    if (!item.empty())
      items.push_back(item);
  return items;
}

// Memory of one prepared descriptor: the code box and the voxel lists.
size_t PreparedBytes(const vtkShapeSimPreparedShape& shape)
{
  return shape.Codes.size() +
         sizeof(float) * (shape.Voxels.size() + shape.Sample.size() + shape.FineSample.size()) +
         sizeof(shape);
}
}

int main(int argc, char** argv)
{
  CLI::App app{ "Measures index size, descriptor memory, search cost and the matrix on 1..P MPI "
                "ranks on the shared bones" };
  std::string resolutions = "32,64", configs = "1x2,1x1,2x1";
  std::string data = std::string(SHAPESIM_SHARED_DATA) + "/bones";
  std::string outDir = (fs::temp_directory_path() / "shapesim-scaling").string();
  std::string jsonFile, shapesim = SHAPESIM_EXECUTABLE, mpirun = SHAPESIM_MPIEXEC;
  int repeats = 1;
  std::vector<std::string> queries = {
    "TLEM2_MRI/femur_r.ply", "JIA_MRI/talus_l.ply", "MC22/pelvis.ply"
  };
  app.add_option("--resolutions", resolutions, "Collection resolutions")->capture_default_str();
  app.add_option("--configs", configs, "RxT: R ranks with T threads each")->capture_default_str();
  app.add_option("--repeats", repeats, "Runs per matrix config (the fastest counts)")
    ->capture_default_str();
  app.add_option("--data", data, "Folder of meshes")->capture_default_str();
  app.add_option("--out", outDir, "Scratch folder (indexes, matrices)")->capture_default_str();
  app.add_option("--json", jsonFile, "Also write all measurements as JSON here");
  app.add_option("--shapesim", shapesim, "shapesim program")->capture_default_str();
  app.add_option("--mpirun", mpirun, "mpirun program (empty: single rank only)")
    ->capture_default_str();
  app.add_option("--queries", queries, "Search queries, relative to --data (comma-separated)")
    ->delimiter(',')
    ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  if (!fs::is_directory(data))
  {
    std::cerr << "BenchmarkScaling: no data folder " << data << "\n";
    return 2;
  }
  fs::create_directories(outDir);
  nlohmann::json all;
  all["machine"] = { { "cores", std::thread::hardware_concurrency() },
    { "load_average_at_start", LoadAverage() } };
  std::cout << "# ShapeSim scaling benchmark\n\n"
            << "cores: " << std::thread::hardware_concurrency()
            << ", load average (1/5/15 min) at start: " << LoadAverage() << "\n"
            << "data: " << data << "\n\n";

  try
  {
    for (const std::string& item : Split(resolutions))
    {
      const int resolution = std::stoi(item);
      nlohmann::json atResolution;
      std::cout << "## Resolution " << resolution << "\n\n";

      // Index: bytes per shape, describe time per shape.
      const fs::path db = fs::path(outDir) / ("bones-" + std::to_string(resolution) + ".db");
      fs::remove(db);
      Run indexRun = Execute({ shapesim,
                               "index",
                               data,
                               "-o",
                               db.string(),
                               "--resolution",
                               std::to_string(resolution),
                               "--json",
                               "--quiet" },
        {},
        outDir);
      const nlohmann::json index = ParseJson(indexRun, "index");
      const double entries = index["entries"].get<double>();
      const double bytes = index["bytes"].get<double>();
      atResolution["index"] = { { "entries", entries },
        { "bytes", bytes },
        { "bytes_per_shape", bytes / entries },
        { "wall_seconds", indexRun.Seconds },
        { "seconds_per_shape", index["timings"]["seconds_per_shape"] },
        { "max_rss_mib", indexRun.MaxRssMiB },
        { "load", indexRun.LoadAfter } };
      std::cout << std::fixed << std::setprecision(3) << "index: " << entries << " shapes, "
                << bytes / 1024.0 << " KiB (" << bytes / entries / 1024.0 << " KiB per shape), "
                << index["timings"]["seconds_per_shape"].get<double>() << " s per shape described, "
                << indexRun.Seconds << " s wall, load " << indexRun.LoadAfter << "\n";

      // Prepared descriptors in memory (what each rank holds per shape).
      {
        vtkNew<vtkShapeSimShapeIndex> reader;
        vtkNew<vtkShapeSimErrorObserver> readerErrors;
        readerErrors->ObserveErrorsOf(reader);
        std::vector<vtkShapeSimIndexEntry> list;
        if (!reader->Open(db.string(), false) ||
            !vtkShapeSimShapeIndexRows::ReadEntries(reader, list))
        {
          throw std::runtime_error(db.string() + ": " + readerErrors->GetLastError());
        }
        double prepared = 0.0, codes = 0.0, occupied = 0.0, largest = 0.0;
        for (auto& entry : list)
        {
          std::string error;
          auto shape = vtkShapeSimDescriptorMatching::Prepare(entry.Descriptor, &error);
          if (!shape)
            throw std::runtime_error(entry.Path + ": " + error);
          prepared += static_cast<double>(PreparedBytes(*shape));
          largest = std::max(largest, static_cast<double>(PreparedBytes(*shape)));
          codes += static_cast<double>(shape->Codes.size());
          occupied += static_cast<double>(shape->CountOccupied());
        }
        const double n = static_cast<double>(list.size());
        atResolution["descriptor"] = { { "prepared_bytes_mean", prepared / n },
          { "prepared_bytes_max", largest },
          { "lattice_voxels_mean", codes / n },
          { "occupied_voxels_mean", occupied / n },
          { "compression_ratio", codes / n / (bytes / entries) } };
        std::cout << "descriptor in memory: " << prepared / n / 1024.0 << " KiB mean, "
                  << largest / 1024.0 << " KiB largest; lattice box " << codes / n
                  << " voxels mean, " << occupied / n << " occupied; on disk "
                  << codes / n / (bytes / entries) << "x smaller than the box\n";
      }

      // Search: per-entry cost over the whole index, single process.
      nlohmann::json searches = nlohmann::json::array();
      double scanMs = 0.0, totalMs = 0.0, queryS = 0.0;
      for (const std::string& query : queries)
      {
        Run searchRun = Execute({ shapesim,
                                  "search",
                                  (fs::path(data) / query).string(),
                                  "--index",
                                  db.string(),
                                  "-k",
                                  "10",
                                  "--json",
                                  "--quiet" },
          {},
          outDir);
        const nlohmann::json search = ParseJson(searchRun, "search " + query);
        const auto& t = search["timings"];
        // The index is streamed: each entry is read, decompressed and scored
        // in one pass (scan_seconds), which is what a query pays per entry.
        const double perEntryScan = 1000.0 * t["scan_seconds"].get<double>() / entries;
        scanMs += perEntryScan;
        totalMs += t["ms_per_entry"].get<double>();
        queryS += t["query_seconds"].get<double>();
        searches.push_back({ { "query", query },
          { "scan_ms_per_entry", perEntryScan },
          { "ms_per_entry", t["ms_per_entry"] },
          { "query_seconds", t["query_seconds"] },
          { "wall_seconds", searchRun.Seconds },
          { "load", searchRun.LoadAfter } });
      }
      const double q = static_cast<double>(queries.size());
      atResolution["search"] = { { "queries", searches },
        { "scan_ms_per_entry", scanMs / q },
        { "ms_per_entry", totalMs / q },
        { "query_seconds", queryS / q } };
      std::cout << "search (mean of " << queries.size() << " queries): " << scanMs / q
                << " ms per entry (read + decompress + score, 2 threads), query described in "
                << queryS / q << " s\n\n";

      // A 2-shard index written by 2 ranks (parallel indexing), and search
      // over it on 1 and 2 ranks.
      if (!mpirun.empty())
      {
        const fs::path sharded =
          fs::path(outDir) / ("bones-" + std::to_string(resolution) + "-sharded.db");
        for (int s = 1; s <= 2; ++s)
          fs::remove(fs::path(outDir) / ("bones-" + std::to_string(resolution) + "-sharded-" +
                                          std::to_string(s) + "-of-2.db"));
        Run shardRun = Execute({ mpirun,
                                 "--allow-run-as-root",
                                 "--oversubscribe",
                                 "-np",
                                 "2",
                                 shapesim,
                                 "index",
                                 data,
                                 "-o",
                                 sharded.string(),
                                 "--shards",
                                 "2",
                                 "--resolution",
                                 std::to_string(resolution),
                                 "--json",
                                 "--quiet" },
          {},
          outDir);
        ParseJson(shardRun, "index --shards 2 on 2 ranks");
        std::cout << "index, 2 shards on 2 ranks: " << shardRun.Seconds
                  << " s wall (one rank: " << indexRun.Seconds << " s, speed-up "
                  << indexRun.Seconds / shardRun.Seconds << "), load " << shardRun.LoadAfter
                  << "\n";
        nlohmann::json shardedSearch = nlohmann::json::array();
        for (int ranks : { 1, 2 })
        {
          double wall = 0.0, scan = 0.0, described = 0.0;
          for (const std::string& query : queries)
          {
            std::vector<std::string> args;
            if (ranks > 1)
              args = {
                mpirun, "--allow-run-as-root", "--oversubscribe", "-np", std::to_string(ranks)
              };
            args.insert(args.end(),
              { shapesim,
                "search",
                (fs::path(data) / query).string(),
                "--index",
                sharded.string(),
                "-k",
                "10",
                "--json",
                "--quiet" });
            Run run = Execute(args, {}, outDir);
            const nlohmann::json report = ParseJson(run, "sharded search " + query);
            wall += run.Seconds;
            scan += report["timings"]["scan_seconds"].get<double>();
            described += report["timings"]["query_seconds"].get<double>();
          }
          shardedSearch.push_back({ { "ranks", ranks },
            { "wall_seconds", wall / q },
            { "query_seconds", described / q },
            { "scan_seconds", scan / q } });
          std::cout << "search over 2 shards on " << ranks << " rank(s): " << wall / q
                    << " s wall per query (query described " << described / q << " s, scan "
                    << scan / q << " s)\n";
        }
        atResolution["sharded"] = { { "index_wall_seconds_2_ranks", shardRun.Seconds },
          { "index_wall_seconds_1_rank", indexRun.Seconds },
          { "search", shardedSearch } };
      }
      std::cout << "\n";

      // Matrix on each config; speed-ups against one rank of one thread.
      nlohmann::json matrices = nlohmann::json::array();
      std::string reference;
      for (const std::string& config : Split(configs))
      {
        const size_t x = config.find('x');
        const int ranks = std::stoi(config.substr(0, x));
        const int threads = x == std::string::npos ? 0 : std::stoi(config.substr(x + 1));
        if (ranks > 1 && mpirun.empty())
        {
          std::cout << config << ": skipped (no mpirun)\n";
          continue;
        }
        const fs::path csv =
          fs::path(outDir) / ("matrix-" + std::to_string(resolution) + "-" + config + ".csv");
        std::vector<std::string> args;
        if (ranks > 1)
        {
          args = { mpirun, "--allow-run-as-root", "--oversubscribe", "-np", std::to_string(ranks) };
          if (threads > 0)
          {
            args.insert(args.end(), { "-x", "VTK_SMP_MAX_THREADS=" + std::to_string(threads) });
          }
        }
        args.insert(args.end(),
          { shapesim,
            "matrix",
            data,
            "-o",
            csv.string(),
            "--png",
            "none",
            "--resolution",
            std::to_string(resolution),
            "--json",
            "--quiet" });
        std::vector<std::string> env;
        if (threads > 0)
        {
          env.push_back("VTK_SMP_MAX_THREADS=" + std::to_string(threads));
        }
        Run best;
        nlohmann::json bestJson;
        for (int r = 0; r < repeats; ++r)
        {
          fs::remove(csv);
          Run run = Execute(args, env, outDir);
          nlohmann::json report = ParseJson(run, "matrix " + config);
          if (r == 0 || run.Seconds < best.Seconds)
          {
            best = run;
            bestJson = report;
          }
        }
        const std::string text = ReadAll(csv);
        if (reference.empty())
        {
          reference = text;
        }
        const auto& t = bestJson["timings"];
        matrices.push_back({ { "config", config },
          { "ranks", ranks },
          { "threads", threads },
          { "shapes", bestJson["shapes"] },
          { "wall_seconds", best.Seconds },
          { "describe_seconds", t["describe_seconds"] },
          { "score_seconds", t["score_seconds"] },
          { "max_rss_mib", best.MaxRssMiB },
          { "csv_identical", text == reference },
          { "load_before", best.LoadBefore },
          { "load_after", best.LoadAfter } });
      }
      double baseline = 0.0;
      for (const auto& m : matrices)
        if (m["config"] == "1x1")
          baseline = m["wall_seconds"].get<double>();
      std::cout << "matrix of " << entries << " shapes (all pairs):\n\n"
                << "| ranks x threads | wall s | describe s | score s | max RSS MiB | speed-up "
                   "vs 1x1 | efficiency per core | CSV identical to first | load before / after |\n"
                << "|---|---|---|---|---|---|---|---|---|\n";
      for (auto& m : matrices)
      {
        const int cores =
          std::min<int>(m["ranks"].get<int>() * std::max(1, m["threads"].get<int>()),
            static_cast<int>(std::thread::hardware_concurrency()));
        const double speedup = baseline > 0.0 ? baseline / m["wall_seconds"].get<double>() : 0.0;
        m["speedup_vs_1x1"] = speedup;
        m["efficiency"] = speedup / cores;
        std::cout << "| " << m["config"].get<std::string>() << " | "
                  << m["wall_seconds"].get<double>() << " | " << m["describe_seconds"].get<double>()
                  << " | " << m["score_seconds"].get<double>() << " | "
                  << m["max_rss_mib"].get<double>() << " | " << speedup << " | " << speedup / cores
                  << " | " << (m["csv_identical"].get<bool>() ? "yes" : "NO") << " | "
                  << m["load_before"].get<std::string>() << " / "
                  << m["load_after"].get<std::string>() << " |\n";
      }
      atResolution["matrix"] = matrices;
      all["resolution_" + std::to_string(resolution)] = atResolution;
      std::cout << "\n" << std::flush;
      if (!jsonFile.empty())
      {
        std::ofstream(jsonFile) << all.dump(2) << "\n"; // so far, in case a later one is cut short
      }
    }
  }
  catch (const std::exception& e)
  {
    std::cerr << "BenchmarkScaling: " << e.what() << "\n";
    return 1;
  }
  all["machine"]["load_average_at_end"] = LoadAverage();
  std::cout << "load average at end: " << LoadAverage() << "\n";
  if (!jsonFile.empty())
  {
    std::ofstream(jsonFile) << all.dump(2) << "\n";
  }
  return 0;
}
