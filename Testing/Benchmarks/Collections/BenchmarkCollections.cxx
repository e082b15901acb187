// Measures collection work as a user runs it, whole processes of `shapesim`:
//  - index: seconds per shape, bytes per shape;
//  - search: wall time per query on the bone index and on an index of the
//    same entries replicated R times; the slope is the cost per index entry
//    per query (loading, decompression, pose search, scoring), the intercept
//    the query's own description;
//  - matrix: all shared bones end to end (describe + all pairs), and from
//    the index (all pairs only).
// Prints the machine's load with the figures: the machine is shared.
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimIndexScan.h"
#include "vtkShapeSimIndexScanHits.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeIndexRows.h"
#include "vtkShapeSimSurfaceLoader.h"

#include "vtkImageData.h"
#include "vtkPolyData.h"

#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace
{
struct Run
{
  double Seconds = 0.0;
  int Code = -1;
  std::string Stdout;
};

Run Shapesim(const std::string& arguments)
{
  const auto start = Clock::now();
  Run run;
  FILE* pipe =
    popen((std::string(SHAPESIM_EXECUTABLE) + " " + arguments + " 2>/dev/null").c_str(), "r");
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    run.Stdout.append(buffer.data(), n);
  const int status = pclose(pipe);
  run.Code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.Seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (run.Code != 0)
  {
    std::cerr << "failed (" << run.Code << "): shapesim " << arguments << "\n";
    std::exit(1);
  }
  return run;
}

std::string Load()
{
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string Cpu()
{
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0)
      return line.substr(line.find(':') + 2);
  return "unknown";
}

// An index holding `replicas` copies of every entry of `source`.
void Replicate(const fs::path& source, const fs::path& target, int replicas)
{
  fs::remove(target);
  vtkNew<vtkShapeSimShapeIndex> in, out;
  std::vector<vtkShapeSimIndexEntry> entries;
  if (!in->Open(source.string(), false) || !vtkShapeSimShapeIndexRows::ReadEntries(in, entries) ||
      !out->Create(target.string(), in->GetResolution(), in->GetNumberOfBins()) || !out->Begin())
  {
    std::cerr << "cannot replicate " << source << "\n";
    std::exit(1);
  }
  for (int r = 0; r < replicas; ++r)
    for (auto entry : entries)
    {
      entry.Key += "#" + std::to_string(r);
      vtkShapeSimShapeIndexRows::Put(out, entry);
    }
  out->Commit();
}
}

// In-process: one query against an index through vtkShapeSimIndexScan (what
// `search` runs per index file), seconds for the whole scan.
double ScanSeconds(const std::string& queryFile, const fs::path& db, size_t* entries)
{
  vtkNew<vtkShapeSimShapeIndex> index;
  index->Open(db.string(), false);
  vtkNew<vtkShapeSimSurfaceLoader> loader;
  vtkSmartPointer<vtkPolyData> surface = loader->Load(queryFile);
  vtkNew<vtkShapeSimShapeDescriptor> descriptor;
  descriptor->SetInputData(surface);
  descriptor->SetResolution(index->GetResolution());
  descriptor->Update();
  std::string error;
  auto query = vtkShapeSimDescriptorMatching::Prepare(descriptor->GetOutput(), &error);
  vtkNew<vtkShapeSimDescriptorMatcher> matcher;
  vtkNew<vtkShapeSimIndexScan> scan; // for its default batch size
  std::vector<vtkShapeSimIndexHit> hits;
  const auto start = Clock::now();
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  if (!query || !vtkShapeSimScanIndex(index, matcher, *query, scan->GetBatchSize(), hits, nullptr))
  {
    std::cerr << "scan failed: " << error << indexErrors->GetLastError() << "\n";
    std::exit(1);
  }
  *entries = hits.size();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

int main(int argc, char** argv)
{
  fs::path bones = fs::path(SHAPESIM_SHARED_DATA) / "bones";
  std::vector<int> resolutions = { 32 };
  int replicas = 20;
  int queries = 5;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--bones") && i + 1 < argc)
      bones = argv[++i];
    else if (!std::strcmp(argv[i], "--replicas") && i + 1 < argc)
      replicas = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--queries") && i + 1 < argc)
      queries = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--scan") && i + 2 < argc)
    {
      // Only the in-process scan of one query against one index.
      const fs::path db = argv[++i];
      const std::string query = argv[++i];
      size_t entries = 0;
      const double seconds = ScanSeconds(query, db, &entries);
      std::cout << "scan of " << entries << " entries: " << seconds << " s, "
                << 1000.0 * seconds / entries << " ms per entry (load " << Load() << ")\n";
      return 0;
    }
    else if (!std::strcmp(argv[i], "--resolutions") && i + 1 < argc)
    {
      resolutions.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');)
        resolutions.push_back(std::stoi(item));
    }
    else
    {
      std::cerr << "usage: " << argv[0]
                << " [--bones DIR] [--resolutions 32,48] [--replicas R] [--queries Q]"
                   " | --scan INDEX QUERY\n";
      return 2;
    }
  }
  const fs::path work = fs::temp_directory_path() / "shapesim-benchmark-collections";
  fs::create_directories(work);
  std::cout << "Machine: " << Cpu() << ", " << std::thread::hardware_concurrency()
            << " hardware threads; load average at start " << Load() << "\n\n";

  // Queries: spread over the sorted bone files.
  std::vector<std::string> files;
  for (const auto& item : fs::recursive_directory_iterator(bones))
    if (item.path().extension() == ".ply")
      files.push_back(item.path().string());
  std::sort(files.begin(), files.end());
  std::vector<std::string> chosen;
  for (int q = 0; q < queries && q < static_cast<int>(files.size()); ++q)
    chosen.push_back(files[q * files.size() / queries]);

  std::cout
    << "| resolution | shapes | index s/shape | index bytes/shape | search wall (" << files.size()
    << " entries) | search wall (" << files.size() * replicas
    << " entries) | ms per entry per query | query describe s | matrix --index s | ms per pair |\n";
  std::cout << "|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<std::string> inProcess;
  for (int resolution : resolutions)
  {
    const fs::path db = work / ("bones-" + std::to_string(resolution) + ".db");
    const fs::path big =
      work / ("bones-" + std::to_string(resolution) + "-x" + std::to_string(replicas) + ".db");
    fs::remove(db);
    const Run index = Shapesim("index " + bones.string() + " -o " + db.string() + " --resolution " +
                               std::to_string(resolution) + " --json -q");
    const auto indexed = nlohmann::json::parse(index.Stdout);
    const double shapes = indexed["entries"].get<double>();
    Replicate(db, big, replicas);

    double small = 0.0, large = 0.0, describe = 0.0;
    for (const std::string& query : chosen)
    {
      const Run a = Shapesim("search " + query + " --index " + db.string() + " -k 10 --json -q");
      const Run b = Shapesim("search " + query + " --index " + big.string() + " -k 10 --json -q");
      small += a.Seconds / chosen.size();
      large += b.Seconds / chosen.size();
      describe +=
        nlohmann::json::parse(b.Stdout)["timings"]["query_seconds"].get<double>() / chosen.size();
    }
    const double perEntry = 1000.0 * (large - small) / (shapes * (replicas - 1));
    size_t scanned = 0;
    double scan = 0.0;
    for (const std::string& query : chosen)
    {
      scan += ScanSeconds(query, big, &scanned) / chosen.size();
    }
    inProcess.push_back("| " + std::to_string(resolution) + " | " + std::to_string(scanned) +
                        " | " + std::to_string(scan) + " s | " +
                        std::to_string(1000.0 * scan / scanned) + " |");
    const Run matrix = Shapesim("matrix --index " + db.string() + " --png none --json -q");
    const double pairs = shapes * shapes;
    std::cout << std::fixed << std::setprecision(3) << "| " << resolution << " | " << shapes
              << " | " << indexed["timings"]["seconds_per_shape"].get<double>() << " | "
              << std::setprecision(0) << fs::file_size(db) / shapes << " | " << std::setprecision(2)
              << small << " s | " << large << " s | " << std::setprecision(3) << perEntry << " | "
              << describe << " | " << matrix.Seconds << " | " << 1000.0 * matrix.Seconds / pairs
              << " |\n";
  }
  std::cout << "\nIn process (vtkShapeSimIndexScan, query described beforehand):\n\n"
            << "| resolution | entries | scan | ms per entry |\n|---|---|---|---|\n";
  for (const std::string& row : inProcess)
    std::cout << row << "\n";
  // The whole matrix from the meshes, at the default resolution.
  const Run full =
    Shapesim("matrix " + bones.string() + " -o " + (work / "matrix.csv").string() + " --json -q");
  const auto report = nlohmann::json::parse(full.Stdout);
  std::cout << "\nmatrix of " << report["shapes"] << " bones from the meshes at resolution "
            << report["resolution"] << ": " << std::setprecision(1) << full.Seconds << " s wall ("
            << report["timings"]["describe_seconds"].get<double>() << " s describing, "
            << report["timings"]["score_seconds"].get<double>()
            << " s scoring, heat map included)\n";
  std::cout << "load average at end " << Load() << "\n";
  return 0;
}
