// The embedding pre-filter of collection search, measured (issue 13):
//
//  generate --count N --resolution R --seed S -o DB
//      a collection of N shapes of the `generate` families (box, ellipsoid,
//      torus, capsule, banana, apple) with random proportions and a random
//      pose, described at lattice resolution R into a ShapeSim index DB.
//  recall --index DB [--queries Q] [--variants V;V;...] [--json FILE]
//      for Q queries of DB (all when Q is 0: leave-one-out), the exhaustive
//      top 10 by the exact matcher score (vtkShapeSimDescriptorMatcher, the
//      defaults of `search`), with and without reflections; then for each
//      embedding variant "gx,gy,gz,cell,channels" the fraction of queries
//      whose exhaustive top 10 is inside the embedding's top K (K = 10, 20,
//      50, 100, 200), searched with the query's poses (vtkShapeSimShapeEmbedding
//      QueryPoses) in an exact flat vtkShapeSimEmbeddingIndex.
//  ann --index DB [--index DB2] --sizes 1000,...,1000000 [--queries Q]
//      [--probes P] [--json FILE]
//      query time and memory of vtkShapeSimEmbeddingIndex against its size,
//      flat and IVF, on the embeddings of the given indexes plus random
//      perturbations of them (each copy: every component + N(0, sigma), sigma
//      = PerturbationSigma x the component's standard deviation over the real
//      embeddings, clamped to [0, 1]); the IVF's recall of the flat top K.
//      With --retrain the vectors are added in one batch, so an IVF is trained
//      at its final size (sqrt(N) lists), not on the first 10^5.
//  search --index DB [--queries Q] [--seed S] [--json FILE] [--truth FILE]
//      the search itself (vtkShapeSimIndexSearch, the defaults of `search`):
//      for Q random entries of DB as queries (their stored descriptors), the
//      default search (embedding pre-filter, shortlist, exact re-rank)
//      against Exhaustive, k = 11 (the query's own entry first, then its
//      leave-one-out top 10), with and without reflections: the fraction of
//      queries with the same 10 entries and the same top 1 (and with the
//      same 11 NVEs, entries equal up to exact NVE ties), and CPU and wall
//      seconds per query of each (--reflection proper|mirrors|both; --shortlist
//      K per shard, default that of `search`). An index without embeddings
//      gets them first (a writer's Begin/Commit fills the table). With
//      --truth FILE the exhaustive results (top 11 paths and NVEs, CPU and
//      wall seconds per query) are read from FILE when it holds them for
//      this index's entry count, seed, queries and reflection setting, else
//      computed and written to it: an exhaustive query of 10^4 entries costs
//      ~15 CPU-s, so a 100-query truth is computed once. The JSON report
//      holds every query's default top 11 (paths, NVEs) for comparing
//      builds.
//  growth --index DB [--queries Q] [--sizes N1,N2,...] [--seed S]
//      [--reflection proper|mirrors|both] [--variants V] [-o DIR] [--json FILE]
//      how the shortlist K needed for a query's exhaustive top 10 grows with
//      the collection: nested random subsets of DB of the given sizes, Q
//      queries in all of them; per subset the K needed (median, 90 %, 99 %,
//      all) by the embedding (the stored one; or variant V, as in recall)
//      against the exact matcher score; -o DIR keeps the exact scores. Also
//      the K needed for the exhaustive top 10's NVEs only (the entries may
//      differ among exact NVE ties, which the scan orders by position), the
//      K needed if such ties were ordered by the embedding distance to the
//      query (then by position), and the entries tied with the 10th.
//      With --expand M,...:K2,... [--first K1,...] [--rounds R,...]
//      [--seed-embedding stored,poses] also query expansion through the
//      neighbours, simulated on the same scores (see Growth below): per
//      (K1, M, K2, R) the queries that keep their exhaustive top 10 and the
//      entries scored.
//  growth-stream --index DB -o DIR [--queries Q] [--sizes ...] [--seed S]
//      [--reflection R] [--json FILE]
//      growth for an index too large for memory: the exact scores from the
//      exhaustive search (streamed), the stored embeddings; same queries,
//      subsets and cache files as growth.
//  scale --index DB --sizes 1000,...,1000000 [--queries Q] [--probes P]
//      [--work DIR] [--exhaustive-at N] [--seed S] [--json FILE] [--keep]
//      query time of the search itself (vtkShapeSimIndexSearch, the defaults
//      of `search`) against the index's size, through the flat pre-filter
//      (every stored embedding read from SQLite and searched) and through the
//      stored embedding lists (vtkShapeSimEmbeddingLists: the probed lists'
//      rows only). Per size an index DIR/scale-N.db of N entries: the rows of
//      DB (entries of format 2 or 3, their codes blobs copied as they are)
//      and copies of them, row i a copy of DB's row i mod n with its codes
//      blob copied (so the file holds N blobs) and its embedding perturbed as
//      `ann` does (every component + N(0, 0.25 x its spread over DB's
//      embeddings), clamped to [0, 1]; seed fixed). First searched flat, then
//      its lists trained by a writer's Begin/Commit (timed), then searched
//      through them. Q queries: real entries of DB (their stored
//      descriptors), k = 11, proper and with mirrors; per query wall and CPU
//      of the whole search, of the ANN part (lists or flat: reading the
//      embeddings, distances, the shortlist) and of the re-rank (the
//      shortlist's rows read and scored), each search in a child process
//      (`scale-search`) whose peak RSS is reported; the lists' top 11 against
//      the flat one, and at N = --exhaustive-at against the exhaustive scan.
//      The files are removed after each size unless --keep. --no-flat reads
//      the flat searches from an earlier run's DIR/scale-N-flat.json (the
//      index is built the same way: same seed); --more-probes P,... searches
//      the lists again with those Probes and compares them with the flat
//      top 10 (DIR/scale-N-lists-pP.json).
// Prints the machine's load with the figures: the machine is shared.
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimEmbeddingIndex.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimIndexSearch.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkShapeSimShapeEmbedding.h"
#include "vtkShapeSimShapeIndex.h"
#include "vtkShapeSimShapeSource.h"
#include "vtkShapeSimShardedIndex.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkTransform.h"
#include "vtkTransformPolyDataFilter.h"

#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using Clock = std::chrono::steady_clock;

namespace
{
constexpr int TopN = 10;
const std::vector<int> ShortlistSizes{ 10, 20, 50, 100, 200 };
constexpr double PerturbationSigma = 0.25;

double Seconds(Clock::time_point since)
{
  return std::chrono::duration<double>(Clock::now() - since).count();
}

std::string Load()
{
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

double PeakRssMegabytes()
{
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
  {
    if (line.rfind("VmHWM:", 0) == 0)
    {
      return std::stod(line.substr(6)) / 1024.0;
    }
  }
  return 0.0;
}

std::vector<std::string> Split(const std::string& text, char separator)
{
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, separator);)
  {
    if (!part.empty())
    {
      parts.push_back(part);
    }
  }
  return parts;
}

struct Options
{
  std::string Mode;
  std::vector<std::string> Indexes;
  std::string Output;
  std::string Json;
  int Count = 1000;
  int Resolution = 16;
  unsigned long long Seed = 1;
  int Queries = 0;
  int Probes = 32;
  std::string Variants = "10,6,6,0.5,1";
  bool VariantsGiven = false; // growth: the stored embedding unless given
  std::vector<long long> Sizes{ 1000, 10000, 100000, 1000000 };
  bool Retrain = false;
  std::string Reflection = "both"; // search: proper, mirrors or both
  int Shortlist = 0;               // search: vtkShapeSimIndexSearch's ShortlistSize
  std::string Work = ".";          // scale: where the indexes are built
  std::string QueryIndex;          // scale-search: the queries' descriptors
  std::string Label;               // scale-search: what is searched
  long long ExhaustiveAt = 0;      // scale: the size compared with the exhaustive scan
  bool Exhaustive = false;         // scale-search: also the exhaustive scan
  bool Keep = false;               // scale: keep the built indexes
  bool NoFlat = false;             // scale: the flat searches of an earlier run (its JSON)
  std::vector<int> MoreProbes;     // scale: the lists searched again with these Probes
  std::string Self;                // argv[0]
  std::string Truth;               // search: the exhaustive results' file
  // growth: query expansion simulated (--expand M,...:K2,..., --first K1,...,
  // --rounds R,..., --seed-embedding stored,poses).
  std::vector<int> ExpandSeeds, ExpandSizes, FirstSizes{ 20, 50, 100, 200, 300 }, Rounds{ 1 };
  std::vector<std::string> SeedEmbeddings{ "stored" };
};

Options Parse(int argc, char* argv[])
{
  Options options;
  if (argc < 2)
  {
    std::cerr << "usage: BenchmarkEmbedding generate|recall|ann [options] (see the source)\n";
    std::exit(2);
  }
  options.Mode = argv[1];
  options.Self = argv[0];
  for (int i = 2; i < argc; ++i)
  {
    const std::string a = argv[i];
    auto next = [&]() -> std::string
    {
      if (i + 1 >= argc)
      {
        std::cerr << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--index")
      options.Indexes.push_back(next());
    else if (a == "-o")
      options.Output = next();
    else if (a == "--json")
      options.Json = next();
    else if (a == "--count")
      options.Count = std::stoi(next());
    else if (a == "--resolution")
      options.Resolution = std::stoi(next());
    else if (a == "--seed")
      options.Seed = std::stoull(next());
    else if (a == "--queries")
      options.Queries = std::stoi(next());
    else if (a == "--probes")
      options.Probes = std::stoi(next());
    else if (a == "--variants")
    {
      options.Variants = next();
      options.VariantsGiven = true;
    }
    else if (a == "--shortlist")
      options.Shortlist = std::stoi(next());
    else if (a == "--reflection")
      options.Reflection = next();
    else if (a == "--retrain")
      options.Retrain = true;
    else if (a == "--work")
      options.Work = next();
    else if (a == "--query-index")
      options.QueryIndex = next();
    else if (a == "--label")
      options.Label = next();
    else if (a == "--exhaustive-at")
      options.ExhaustiveAt = std::stoll(next());
    else if (a == "--exhaustive")
      options.Exhaustive = true;
    else if (a == "--keep")
      options.Keep = true;
    else if (a == "--no-flat")
      options.NoFlat = true;
    else if (a == "--more-probes")
    {
      for (const auto& p : Split(next(), ','))
        options.MoreProbes.push_back(std::stoi(p));
    }
    else if (a == "--truth")
      options.Truth = next();
    else if (a == "--expand" || a == "--first" || a == "--rounds")
    {
      const std::string value = next();
      const auto halves = Split(value, ':');
      auto numbers = [&](const std::string& text)
      {
        std::vector<int> list;
        for (const auto& p : Split(text, ','))
          list.push_back(std::stoi(p));
        return list;
      };
      if (a == "--expand")
      {
        if (halves.size() != 2)
        {
          std::cerr << "--expand M,...:K2,...: " << value << "\n";
          std::exit(2);
        }
        options.ExpandSeeds = numbers(halves[0]);
        options.ExpandSizes = numbers(halves[1]);
      }
      else
        (a == "--first" ? options.FirstSizes : options.Rounds) = numbers(value);
    }
    else if (a == "--seed-embedding")
      options.SeedEmbeddings = Split(next(), ',');
    else if (a == "--sizes")
    {
      options.Sizes.clear();
      for (const auto& s : Split(next(), ','))
        options.Sizes.push_back(std::stoll(s));
    }
    else
    {
      std::cerr << "unknown option " << a << "\n";
      std::exit(2);
    }
  }
  return options;
}

// --- generate -------------------------------------------------------------

vtkSmartPointer<vtkPolyData> RandomShape(std::mt19937_64& random, std::string& name)
{
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto in = [&](double lo, double hi) { return lo + (hi - lo) * unit(random); };
  static const char* families[] = { "box", "ellipsoid", "torus", "capsule", "banana", "apple" };
  const int family = static_cast<int>(random() % 6);
  vtkNew<vtkShapeSimShapeSource> source;
  source->SetShapeByName(families[family]);
  source->SetResolution(32);
  switch (family)
  {
    case 0:
      source->SetSize(in(0.4, 2.0), in(0.4, 2.0), in(0.4, 2.0));
      break;
    case 1:
      source->SetSize(in(0.3, 1.5), in(0.3, 1.5), in(0.3, 1.5));
      break;
    case 2:
      source->SetLength(1.0);
      source->SetRadius(in(0.15, 0.6));
      break;
    case 3:
      source->SetRadius(in(0.2, 0.6));
      source->SetLength(in(0.0, 3.0));
      break;
    case 4:
      source->SetRadius(in(0.2, 0.5));
      source->SetLength(in(1.0, 3.0));
      source->SetBendAngle(in(0.2, 2.5));
      source->SetTaper(in(0.0, 0.7));
      break;
    default:
      source->SetRadius(1.0);
      source->SetDimpleDepth(in(0.0, 0.45));
      break;
  }
  // A uniformly random rotation (normalised Gaussian quaternion), a shift
  // and a scale: the descriptor's canonical pose must undo them.
  std::normal_distribution<double> gaussian;
  double q[4], norm = 0.0;
  for (double& c : q)
  {
    c = gaussian(random);
    norm += c * c;
  }
  norm = std::sqrt(norm);
  vtkNew<vtkTransform> pose;
  pose->PostMultiply();
  pose->Scale(in(0.5, 2.0), 1.0, 1.0);
  const double scale = pose->GetMatrix()->GetElement(0, 0);
  pose->Identity();
  pose->Scale(scale, scale, scale);
  pose->RotateWXYZ(
    2.0 * std::acos(std::min(1.0, std::abs(q[0]) / norm)) * 180.0 / M_PI, q[1], q[2], q[3]);
  pose->Translate(in(-10, 10), in(-10, 10), in(-10, 10));
  vtkNew<vtkTransformPolyDataFilter> moved;
  moved->SetInputConnection(source->GetOutputPort());
  moved->SetTransform(pose);
  moved->Update();
  name = families[family];
  return moved->GetOutput();
}

int Generate(const Options& options)
{
  std::mt19937_64 random(options.Seed);
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  if (!index->Create(options.Output, options.Resolution, 200) || !index->Begin())
  {
    std::cerr << indexErrors->GetLastError() << "\n";
    return 1;
  }
  vtkNew<vtkShapeSimShapeDescriptor> describe;
  describe->SetResolution(options.Resolution);
  const auto start = Clock::now();
  std::cout << "load before: " << Load() << "\n";
  for (int i = 0; i < options.Count; ++i)
  {
    std::string family;
    auto shape = RandomShape(random, family);
    describe->SetInputData(shape);
    describe->Update();
    std::ostringstream name;
    name << "generated/" << std::setw(6) << std::setfill('0') << i << "-" << family;
    if (describe->GetErrorCode() ||
        !index->PutDescriptor(name.str().c_str(),
          name.str().c_str(),
          ("seed-" + std::to_string(options.Seed) + "-" + std::to_string(i)).c_str(),
          describe->GetOutput()))
    {
      std::cerr << "cannot describe " << name.str() << ": " << indexErrors->GetLastError() << "\n";
      return 1;
    }
    if ((i + 1) % 100 == 0)
    {
      std::cout << (i + 1) << " shapes, " << Seconds(start) << " s, load " << Load() << "\n";
    }
  }
  if (!index->Commit())
  {
    std::cerr << indexErrors->GetLastError() << "\n";
    return 1;
  }
  std::cout << "generated " << options.Count << " shapes at resolution " << options.Resolution
            << " in " << Seconds(start) << " s (" << Seconds(start) / options.Count
            << " s per shape), load after: " << Load() << "\n";
  return 0;
}

// --- shared: descriptors and embeddings -----------------------------------

struct Collection
{
  std::vector<std::string> Paths;
  std::vector<vtkSmartPointer<vtkImageData>> Descriptors;
};

bool ReadCollection(const std::string& path, Collection& collection)
{
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  vtkNew<vtkTable> entries;
  vtkNew<vtkMultiBlockDataSet> descriptors;
  if (!index->Open(path, false) || !index->ReadEntries(entries, descriptors))
  {
    std::cerr << path << ": " << indexErrors->GetLastError() << "\n";
    return false;
  }
  for (unsigned int b = 0; b < descriptors->GetNumberOfBlocks(); ++b)
  {
    collection.Descriptors.emplace_back(vtkImageData::SafeDownCast(descriptors->GetBlock(b)));
    collection.Paths.push_back(entries->GetValueByName(b, "path").ToString());
  }
  return true;
}

struct Variant
{
  int Grid[3] = { 10, 6, 6 };
  double Cell = 0.5;
  int Channels = 1;
  std::string Name() const
  {
    std::ostringstream out;
    out << Grid[0] << "x" << Grid[1] << "x" << Grid[2] << " cell " << Cell << " channels "
        << Channels;
    return out.str();
  }
};

Variant ParseVariant(const std::string& text)
{
  const auto parts = Split(text, ',');
  if (parts.size() != 5)
  {
    std::cerr << "a variant is gx,gy,gz,cell,channels: " << text << "\n";
    std::exit(2);
  }
  Variant v;
  for (int a = 0; a < 3; ++a)
    v.Grid[a] = std::stoi(parts[a]);
  v.Cell = std::stod(parts[3]);
  v.Channels = std::stoi(parts[4]);
  return v;
}

// Row 0 (the stored embedding) or every pose row of one descriptor.
vtkSmartPointer<vtkFloatArray> Embed(vtkImageData* descriptor,
  const Variant& v,
  bool queryPoses,
  bool allowReflection)
{
  vtkNew<vtkShapeSimShapeEmbedding> embedding;
  embedding->SetGridSize(v.Grid[0], v.Grid[1], v.Grid[2]);
  embedding->SetCellSize(v.Cell);
  embedding->SetChannels(v.Channels);
  embedding->SetQueryPoses(queryPoses);
  embedding->SetAllowReflection(allowReflection);
  embedding->SetInputData(descriptor);
  embedding->Update();
  auto* table = embedding->GetOutput();
  auto* rows = vtkFloatArray::SafeDownCast(table->GetColumnByName("embedding"));
  if (embedding->GetErrorCode() || !rows)
  {
    std::cerr << "embedding failed\n";
    std::exit(1);
  }
  return rows;
}

// --- recall ---------------------------------------------------------------

int Recall(const Options& options)
{
  Collection collection;
  for (const auto& path : options.Indexes)
  {
    if (!ReadCollection(path, collection))
      return 1;
  }
  const int n = static_cast<int>(collection.Descriptors.size());
  std::vector<std::shared_ptr<const vtkShapeSimPreparedShape>> shapes(n);
  for (int i = 0; i < n; ++i)
  {
    std::string error;
    shapes[i] = vtkShapeSimDescriptorMatching::Prepare(collection.Descriptors[i], &error);
    if (!shapes[i])
    {
      std::cerr << collection.Paths[i] << ": " << error << "\n";
      return 1;
    }
  }
  std::vector<int> queries(n);
  std::iota(queries.begin(), queries.end(), 0);
  if (options.Queries > 0 && options.Queries < n)
  {
    std::mt19937_64 random(options.Seed);
    std::shuffle(queries.begin(), queries.end(), random);
    queries.resize(options.Queries);
    std::sort(queries.begin(), queries.end());
  }
  const int nq = static_cast<int>(queries.size());
  nlohmann::json report;
  report["entries"] = n;
  report["queries"] = nq;
  report["load_before"] = Load();
  std::cout << n << " entries, " << nq << " queries (leave-one-out), load " << Load() << std::endl;

  // Exhaustive exact top 10 per query and reflection setting.
  std::vector<std::vector<int>> truth[2];
  for (int reflect = 0; reflect < 2; ++reflect)
  {
    vtkNew<vtkShapeSimDescriptorMatcher> matcher;
    matcher->SetAllowReflection(reflect == 1);
    std::vector<double> scores(static_cast<size_t>(nq) * n);
    const auto start = Clock::now();
    vtkSMPTools::For(0,
      static_cast<vtkIdType>(nq) * n,
      [&](vtkIdType begin, vtkIdType end)
      {
        for (vtkIdType p = begin; p < end; ++p)
        {
          const int q = queries[p / n];
          const int e = static_cast<int>(p % n);
          scores[p] =
            q == e ? 1e300
                   : vtkShapeSimDescriptorMatching::Compare(matcher, *shapes[q], *shapes[e]).NVE;
        }
      });
    const double seconds = Seconds(start);
    std::cout << "exhaustive scores, reflection " << (reflect ? "allowed" : "not allowed") << ": "
              << seconds << " s wall for " << static_cast<double>(nq) * n << " pairs ("
              << 1e3 * seconds / (static_cast<double>(nq) * n) << " ms per pair, 2 threads), load "
              << Load() << std::endl;
    report[reflect ? "exact_mirrors" : "exact_proper"] = { { "seconds", seconds },
      { "pairs", static_cast<double>(nq) * n } };
    truth[reflect].resize(nq);
    for (int qi = 0; qi < nq; ++qi)
    {
      std::vector<int> order(n);
      std::iota(order.begin(), order.end(), 0);
      const double* row = scores.data() + static_cast<size_t>(qi) * n;
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return row[a] < row[b]; });
      order.resize(std::min(TopN, n - 1));
      truth[reflect][qi] = order;
    }
  }

  for (const auto& text : Split(options.Variants, ';'))
  {
    const Variant v = ParseVariant(text);
    // Stored embeddings: row 0 of every entry.
    const auto start = Clock::now();
    std::vector<vtkSmartPointer<vtkFloatArray>> stored(n);
    for (int i = 0; i < n; ++i)
      stored[i] = Embed(collection.Descriptors[i], v, false, false);
    const double embedSeconds = Seconds(start) / n;
    const int d = stored[0]->GetNumberOfComponents();
    vtkNew<vtkShapeSimEmbeddingIndex> ann;
    ann->Initialize(d);
    vtkNew<vtkFloatArray> all;
    all->SetNumberOfComponents(d);
    all->SetNumberOfTuples(n);
    vtkNew<vtkIdTypeArray> ids;
    ids->SetNumberOfTuples(n);
    for (int i = 0; i < n; ++i)
    {
      all->SetTuple(i, stored[i]->GetTuple(0));
      ids->SetValue(i, i);
    }
    if (!ann->AddVectors(ids, all))
      return 1;
    nlohmann::json variantReport;
    variantReport["variant"] = v.Name();
    variantReport["dimension"] = d;
    variantReport["embed_seconds_per_shape"] = embedSeconds;
    std::cout << "variant " << v.Name() << ": dimension " << d << ", " << embedSeconds * 1e3
              << " ms per stored embedding\n";
    for (int reflect = 0; reflect < 2; ++reflect)
    {
      std::vector<int> containedAt(ShortlistSizes.size(), 0), top1At(ShortlistSizes.size(), 0);
      double poses = 0.0, searchSeconds = 0.0, queryEmbedSeconds = 0.0;
      std::vector<int> worstRank(nq, 0);
      for (int qi = 0; qi < nq; ++qi)
      {
        const int q = queries[qi];
        auto t0 = Clock::now();
        auto rows = Embed(collection.Descriptors[q], v, true, reflect == 1);
        queryEmbedSeconds += Seconds(t0);
        poses += rows->GetNumberOfTuples();
        vtkNew<vtkIdTypeArray> found;
        vtkNew<vtkFloatArray> distances;
        t0 = Clock::now();
        ann->Search(rows, ShortlistSizes.back() + 1, found, distances);
        searchSeconds += Seconds(t0);
        // The rank of every entry in the shortlist, the query itself left out.
        std::vector<int> rank(n, 1 << 30);
        int r = 0;
        for (vtkIdType j = 0; j < found->GetNumberOfTuples(); ++j)
        {
          if (found->GetValue(j) != q)
            rank[found->GetValue(j)] = r++;
        }
        int worst = 0;
        for (int e : truth[reflect][qi])
          worst = std::max(worst, rank[e]);
        worstRank[qi] = worst;
        for (size_t k = 0; k < ShortlistSizes.size(); ++k)
        {
          const int K = std::min(ShortlistSizes[k], n - 1);
          containedAt[k] += worst < K;
          top1At[k] += rank[truth[reflect][qi][0]] < K;
        }
      }
      nlohmann::json recall;
      std::cout << "  reflection " << (reflect ? "allowed" : "not allowed") << ", " << poses / nq
                << " query poses: top-" << TopN << " inside top-K:";
      for (size_t k = 0; k < ShortlistSizes.size(); ++k)
      {
        const double fraction = static_cast<double>(containedAt[k]) / nq;
        recall[std::to_string(ShortlistSizes[k])] = fraction;
        std::cout << " K=" << ShortlistSizes[k] << " " << std::fixed << std::setprecision(3)
                  << fraction << std::defaultfloat;
      }
      std::sort(worstRank.begin(), worstRank.end());
      const int p99 = worstRank[std::min<int>(nq - 1, static_cast<int>(std::ceil(0.99 * nq)) - 1)];
      std::cout << "; K needed for 99 %: " << p99 + 1 << ", for all: " << worstRank.back() + 1
                << "; top-1 inside top-10: " << static_cast<double>(top1At[0]) / nq
                << "; query embedding " << 1e3 * queryEmbedSeconds / nq << " ms, search "
                << 1e3 * searchSeconds / nq << " ms\n";
      variantReport[reflect ? "mirrors" : "proper"] = { { "contained", recall },
        { "k_for_99_percent", p99 + 1 },
        { "k_for_all", worstRank.back() + 1 },
        { "query_poses", poses / nq },
        { "query_embed_ms", 1e3 * queryEmbedSeconds / nq },
        { "search_ms", 1e3 * searchSeconds / nq } };
    }
    report["variants"].push_back(variantReport);
  }
  report["load_after"] = Load();
  if (!options.Json.empty())
    std::ofstream(options.Json) << report.dump(2) << "\n";
  return 0;
}

// --- growth ---------------------------------------------------------------

// How the shortlist K that keeps a query's exhaustive top 10 grows with the
// collection: nested random subsets of one index (the first N' entries of a
// random order), the queries among the first of them so they are in every
// subset. Per query the exact score against every entry and the embedding
// distance (the stored embedding, vtkShapeSimShapeEmbedding's defaults, the
// query in all its poses) to every entry are computed once; per subset, the
// K needed is the worst embedding rank (query left out) of the subset's exact
// top 10.
//
// With --expand, query expansion through the neighbours is simulated on the
// same scores: a first shortlist of K1 (--first) entries by the query's
// embedding, exactly scored; then the best M of the scored entries by exact
// score (ties by id) are seeds, each seed's K2 nearest entries by embedding
// (the seed itself and the query left out; the seed's stored embedding, or
// --seed-embedding poses: the seed in every pose the matcher allows, as a
// query) join the scored set; with --rounds R up to R such rounds (0: until
// the best M are all seeds already). Per (K1, M, K2, R, seed embedding) and
// subset: the queries whose exhaustive top 10 is in the scored set (so the
// search would return it, same entries and same top 1) and the entries
// scored (K1 + the new ones; mean and worst over the queries).
namespace
{
struct ExpansionConfig
{
  int First, Seeds, Size, Rounds, Mode; // Mode: index into --seed-embedding
};
// One query's outcome: entries scored, whether its exhaustive top 10 is
// among them (same entries), and whether the scored set's best 10 NVEs are
// the exhaustive ones (the results differ at most among exact NVE ties).
struct ExpansionOutcome
{
  int Scored = 0;
  bool Kept = false, KeptScores = false;
};
}

// The shortlist K one query needs in one subset (`in`), by three criteria:
// the exhaustive top 10's entries (ties by id, as the scan orders them),
// their NVEs only, and the entries when NVE ties are ordered by embedding
// distance; and how many entries tie with the 10th. `exact`: all entries by
// score (ties by id), `byEmbedding`: all by embedding distance. `truth` gets
// the top 10's entries.
struct ShortlistNeeded
{
  int Entries = 0, Scores = 0, ByDistance = 0, Ties = 0;
};

ShortlistNeeded NeededShortlist(const std::vector<double>& scores,
  const std::vector<int>& exact,
  const std::vector<int>& byEmbedding,
  const std::function<bool(int)>& in,
  std::vector<int>& truth)
{
  const int n = static_cast<int>(scores.size());
  ShortlistNeeded needed;
  std::vector<int> rank(n, -1);
  int r = 0;
  for (int e : byEmbedding)
  {
    if (in(e))
      rank[e] = r++;
  }
  truth.clear();
  int worst = 0;
  for (int e : exact)
  {
    if (static_cast<int>(truth.size()) == TopN)
      break;
    if (!in(e))
      continue;
    worst = std::max(worst, rank[e]);
    truth.push_back(e);
  }
  needed.Entries = worst + 1;
  for (int e = 0; e < n; ++e)
    needed.Ties += in(e) && scores[e] == scores[truth.back()];
  std::vector<double> truthScores;
  for (int e : truth)
    truthScores.push_back(scores[e]);
  {
    std::vector<double> best; // the shortlist's best 10 NVEs so far
    int k = 0;
    for (int e : byEmbedding)
    {
      if (!in(e))
        continue;
      ++k;
      best.insert(std::upper_bound(best.begin(), best.end(), scores[e]), scores[e]);
      if (best.size() > static_cast<size_t>(TopN))
        best.pop_back();
      if (best == truthScores)
        break;
    }
    needed.Scores = k;
  }
  {
    // Entries by (NVE, embedding rank): the first 10 of the subset.
    std::vector<int> byScore;
    for (int e : exact)
      if (in(e))
        byScore.push_back(e);
    std::sort(byScore.begin(),
      byScore.end(),
      [&](int a, int b)
      { return scores[a] != scores[b] ? scores[a] < scores[b] : rank[a] < rank[b]; });
    int worstByDistance = 0;
    for (size_t i = 0; i < std::min<size_t>(TopN, byScore.size()); ++i)
      worstByDistance = std::max(worstByDistance, rank[byScore[i]]);
    needed.ByDistance = worstByDistance + 1;
  }
  return needed;
}

// One query's K needed in every subset, on one line.
void PrintNeeded(int qi, int nq, int q, const std::vector<std::vector<ShortlistNeeded>>& needed)
{
  std::cout << "  query " << qi + 1 << " of " << nq << " (entry " << q << "): K needed";
  for (const auto& subset : needed)
    std::cout << " " << subset[qi].Entries;
  std::cout << "; for the NVEs";
  for (const auto& subset : needed)
    std::cout << " " << subset[qi].Scores;
  std::cout << "; ties by distance";
  for (const auto& subset : needed)
    std::cout << " " << subset[qi].ByDistance;
  std::cout << "; NVE ties at the 10th";
  for (const auto& subset : needed)
    std::cout << " " << subset[qi].Ties;
  std::cout << ", load " << Load() << std::endl;
}

// A subset's K needed over the queries (median, 90 %, 99 %, all), printed
// and as a JSON row, for the three criteria of NeededShortlist.
nlohmann::json ReportNeeded(long long size, const std::vector<ShortlistNeeded>& perQuery)
{
  const int nq = static_cast<int>(perQuery.size());
  nlohmann::json row = { { "entries", size } };
  for (int criterion = 0; criterion < 3; ++criterion)
  {
    std::vector<int> per;
    for (const ShortlistNeeded& k : perQuery)
      per.push_back(criterion == 0 ? k.Entries : criterion == 1 ? k.Scores : k.ByDistance);
    auto k = per;
    std::sort(k.begin(), k.end());
    auto at = [&](double f)
    { return k[std::min<int>(nq - 1, std::max(0, static_cast<int>(std::ceil(f * nq)) - 1))]; };
    std::cout << (criterion == 1    ? "    for the NVEs only:"
                   : criterion == 2 ? "    ties by embedding distance:"
                                    : "  N = " + std::to_string(size) + ":")
              << " K needed median " << at(0.5) << ", 90 % " << at(0.9) << ", 99 % " << at(0.99)
              << ", all " << k.back() << " (all / N = " << static_cast<double>(k.back()) / size
              << ")\n";
    const std::string prefix = criterion == 1 ? "nve_" : criterion == 2 ? "distance_ties_" : "";
    row[prefix + "median"] = at(0.5);
    row[prefix + "p90"] = at(0.9);
    row[prefix + "p99"] = at(0.99);
    row[prefix + "all"] = k.back();
    row[prefix + "per_query"] = per;
  }
  std::vector<int> ties;
  for (const ShortlistNeeded& k : perQuery)
    ties.push_back(k.Ties);
  row["ties_at_10th"] = ties;
  return row;
}

// The entries in a random order (the subset of size N' its first N'), the
// subsets' sizes and the number of queries (the first of that order), as
// growth and growth-stream take them. False after a message.
struct GrowthPlan
{
  std::vector<int> Order, Position;
  std::vector<long long> Sizes;
  int Queries = 0;
};

bool PlanGrowth(int n, const Options& options, GrowthPlan& plan)
{
  plan.Order.resize(n);
  std::iota(plan.Order.begin(), plan.Order.end(), 0);
  std::mt19937_64 random(options.Seed);
  std::shuffle(plan.Order.begin(), plan.Order.end(), random);
  plan.Position.resize(n);
  for (int i = 0; i < n; ++i)
    plan.Position[plan.Order[i]] = i;
  for (long long size : options.Sizes)
    if (size <= n)
      plan.Sizes.push_back(size);
  if (plan.Sizes.empty() || plan.Sizes.front() < TopN + 1)
  {
    std::cerr << "--sizes: no size between " << TopN + 1 << " and the " << n << " entries\n";
    return false;
  }
  plan.Queries =
    std::min<int>(options.Queries > 0 ? options.Queries : 20, static_cast<int>(plan.Sizes.front()));
  return true;
}

int Growth(const Options& options)
{
  Collection collection;
  for (const auto& path : options.Indexes)
  {
    if (!ReadCollection(path, collection))
      return 1;
  }
  const int n = static_cast<int>(collection.Descriptors.size());
  // Prepared for the exact scores only when a query's are not in -o.
  std::vector<std::shared_ptr<const vtkShapeSimPreparedShape>> shapes;
  auto prepare = [&]() -> bool
  {
    if (!shapes.empty())
      return true;
    shapes.resize(n);
    for (int i = 0; i < n; ++i)
    {
      std::string error;
      shapes[i] = vtkShapeSimDescriptorMatching::Prepare(collection.Descriptors[i], &error);
      if (!shapes[i])
      {
        std::cerr << collection.Paths[i] << ": " << error << "\n";
        return false;
      }
    }
    return true;
  };
  Variant v;
  if (!options.VariantsGiven)
  {
    vtkNew<vtkShapeSimShapeEmbedding> defaults;
    defaults->GetGridSize(v.Grid);
    v.Cell = defaults->GetCellSize();
    v.Channels = defaults->GetChannels();
  }
  else
  {
    v = ParseVariant(options.Variants);
  }
  GrowthPlan plan;
  if (!PlanGrowth(n, options, plan))
    return 2;
  const std::vector<int>&order = plan.Order, &position = plan.Position;
  const std::vector<long long>& sizes = plan.Sizes;
  const int nq = plan.Queries;
  for (const auto& mode : options.SeedEmbeddings)
  {
    if (mode != "stored" && mode != "poses")
    {
      std::cerr << "--seed-embedding: stored or poses, not " << mode << "\n";
      return 2;
    }
  }
  std::vector<ExpansionConfig> configs;
  if (!options.ExpandSeeds.empty())
  {
    for (int mode = 0; mode < static_cast<int>(options.SeedEmbeddings.size()); ++mode)
      for (int rounds : options.Rounds)
        for (int k1 : options.FirstSizes)
          for (int m : options.ExpandSeeds)
            for (int k2 : options.ExpandSizes)
              configs.push_back({ k1, m, k2, rounds, mode });
  }
  // Stored embeddings of every entry, in one exact flat index.
  vtkNew<vtkShapeSimEmbeddingIndex> ann;
  int d = 0;
  {
    vtkNew<vtkFloatArray> all;
    vtkNew<vtkIdTypeArray> ids;
    for (int i = 0; i < n; ++i)
    {
      auto row = Embed(collection.Descriptors[i], v, false, false);
      if (i == 0)
      {
        d = row->GetNumberOfComponents();
        all->SetNumberOfComponents(d);
        all->SetNumberOfTuples(n);
        ids->SetNumberOfTuples(n);
        ann->Initialize(d);
      }
      all->SetTuple(i, row->GetTuple(0));
      ids->SetValue(i, i);
    }
    if (!ann->AddVectors(ids, all))
      return 1;
  }
  // Every entry by embedding distance to `vectors` (best over its rows).
  auto rankAll = [&](vtkFloatArray* vectors, std::vector<int>& ranked) -> bool
  {
    vtkNew<vtkIdTypeArray> found;
    vtkNew<vtkFloatArray> distances;
    if (!ann->Search(vectors, n, found, distances) || found->GetNumberOfTuples() != n)
    {
      std::cerr << "embedding search failed\n";
      return false;
    }
    ranked.resize(n);
    for (vtkIdType j = 0; j < n; ++j)
      ranked[j] = static_cast<int>(found->GetValue(j));
    return true;
  };
  nlohmann::json report;
  report["entries"] = n;
  report["queries"] = nq;
  report["embedding"] = v.Name();
  report["sizes"] = sizes;
  report["load_before"] = Load();
  std::cout << n << " entries, " << nq << " queries, embedding " << v.Name() << " (dimension " << d
            << "), subsets " << nlohmann::json(sizes).dump() << ", load " << Load() << std::endl;
  const bool settings[2] = { options.Reflection != "mirrors", options.Reflection != "proper" };
  for (int reflect = 0; reflect < 2; ++reflect)
  {
    if (!settings[reflect])
      continue;
    vtkNew<vtkShapeSimDescriptorMatcher> matcher;
    matcher->SetAllowReflection(reflect == 1);
    // needed[s][q]: the K that subset s needs for query q (NeededShortlist).
    std::vector<std::vector<ShortlistNeeded>> needed(
      sizes.size(), std::vector<ShortlistNeeded>(nq));
    // expansion[c][s][q]: config c in subset s for query q.
    std::vector<std::vector<std::vector<ExpansionOutcome>>> expansion(configs.size(),
      std::vector<std::vector<ExpansionOutcome>>(sizes.size(), std::vector<ExpansionOutcome>(nq)));
    // Each seed's neighbours, per seed embedding (computed once per entry).
    std::vector<std::map<int, std::vector<int>>> seedOrders(options.SeedEmbeddings.size());
    double seedSeconds = 0.0;
    const auto start = Clock::now();
    int reused = 0;
    for (int qi = 0; qi < nq; ++qi)
    {
      const int q = order[qi];
      std::vector<double> scores(n);
      // The exact scores of a query are the expensive part (~15 CPU-s for
      // 10^4 entries): kept in --scores DIR, one file per query and setting,
      // so other embeddings are measured against the same truth.
      const std::string cache =
        options.Output.empty() ? std::string()
                               : options.Output + "/" + std::to_string(n) + "-" +
                                   std::to_string(q) + (reflect ? "-mirrors" : "-proper") + ".f64";
      std::ifstream cached(cache, std::ios::binary);
      if (!cache.empty() && cached &&
          cached.read(reinterpret_cast<char*>(scores.data()), n * sizeof(double)) &&
          cached.gcount() == static_cast<std::streamsize>(n * sizeof(double)))
      {
        ++reused;
      }
      else
      {
        if (!prepare())
          return 1;
        vtkSMPTools::For(0,
          n,
          [&](vtkIdType begin, vtkIdType end)
          {
            for (vtkIdType e = begin; e < end; ++e)
              scores[e] =
                e == q
                  ? 1e300
                  : vtkShapeSimDescriptorMatching::Compare(matcher, *shapes[q], *shapes[e]).NVE;
          });
        if (!cache.empty())
          std::ofstream(cache, std::ios::binary)
            .write(reinterpret_cast<const char*>(scores.data()), n * sizeof(double));
      }
      auto poses = Embed(collection.Descriptors[q], v, true, reflect == 1);
      std::vector<int> byEmbedding;
      if (!rankAll(poses, byEmbedding))
        return 1;
      // Entries by exact score, ties by id (as the search orders them).
      std::vector<int> exact(n);
      std::iota(exact.begin(), exact.end(), 0);
      std::stable_sort(
        exact.begin(), exact.end(), [&](int a, int b) { return scores[a] < scores[b]; });
      auto seedOrder = [&](int mode, int seed) -> const std::vector<int>*
      {
        auto& orders = seedOrders[mode];
        auto it = orders.find(seed);
        if (it != orders.end())
          return &it->second;
        const auto seedStart = Clock::now();
        auto vectors = Embed(
          collection.Descriptors[seed], v, options.SeedEmbeddings[mode] == "poses", reflect == 1);
        std::vector<int> ranked;
        if (!rankAll(vectors, ranked))
          return nullptr;
        seedSeconds += Seconds(seedStart);
        return &orders.emplace(seed, std::move(ranked)).first->second;
      };
      std::vector<int> scoredMark(n, -1), seedMark(n, -1);
      int stamp = 0;
      for (size_t s = 0; s < sizes.size(); ++s)
      {
        auto in = [&](int e) { return e != q && position[e] < sizes[s]; };
        std::vector<int> truth;
        needed[s][qi] = NeededShortlist(scores, exact, byEmbedding, in, truth);
        // The best 10 NVEs of a scored set (ascending) against the truth's.
        auto bestScores = [&](const std::vector<int>& set)
        {
          std::vector<double> best;
          for (int e : set)
            best.push_back(scores[e]);
          const size_t keep = std::min<size_t>(TopN, best.size());
          std::partial_sort(best.begin(), best.begin() + keep, best.end());
          best.resize(keep);
          return best;
        };
        const std::vector<double> truthScores = bestScores(truth);
        for (size_t c = 0; c < configs.size(); ++c)
        {
          const ExpansionConfig& config = configs[c];
          ++stamp;
          std::vector<int> scored;
          for (int e : byEmbedding)
          {
            if (static_cast<int>(scored.size()) == config.First)
              break;
            if (in(e))
            {
              scored.push_back(e);
              scoredMark[e] = stamp;
            }
          }
          for (int round = 0; config.Rounds == 0 || round < config.Rounds; ++round)
          {
            std::vector<int> best = scored;
            const size_t m = std::min<size_t>(config.Seeds, best.size());
            std::partial_sort(best.begin(),
              best.begin() + m,
              best.end(),
              [&](int a, int b) { return scores[a] != scores[b] ? scores[a] < scores[b] : a < b; });
            std::vector<int> seeds;
            for (size_t i = 0; i < m; ++i)
              if (seedMark[best[i]] != stamp)
                seeds.push_back(best[i]);
            if (seeds.empty())
              break;
            for (int seed : seeds)
            {
              seedMark[seed] = stamp;
              const std::vector<int>* neighbours = seedOrder(config.Mode, seed);
              if (!neighbours)
                return 1;
              int taken = 0;
              for (int e : *neighbours)
              {
                if (taken == config.Size)
                  break;
                if (e == seed || !in(e))
                  continue;
                ++taken;
                if (scoredMark[e] != stamp)
                {
                  scoredMark[e] = stamp;
                  scored.push_back(e);
                }
              }
            }
          }
          ExpansionOutcome& outcome = expansion[c][s][qi];
          outcome.Scored = static_cast<int>(scored.size());
          outcome.Kept =
            std::all_of(truth.begin(), truth.end(), [&](int e) { return scoredMark[e] == stamp; });
          outcome.KeptScores = bestScores(scored) == truthScores;
        }
      }
      PrintNeeded(qi, nq, q, needed);
    }
    nlohmann::json rows;
    std::cout << "reflection " << (reflect ? "allowed" : "not allowed") << " (" << nq
              << " queries, " << Seconds(start) << " s, exact scores of " << reused
              << " read from -o";
    if (!configs.empty())
      std::cout << ", seeds' embedding searches " << seedSeconds << " s";
    std::cout << "):\n";
    for (size_t s = 0; s < sizes.size(); ++s)
    {
      nlohmann::json row = ReportNeeded(sizes[s], needed[s]);
      if (!configs.empty())
      {
        // Per config: queries kept (both criteria), mean and worst scored.
        struct Outcome
        {
          size_t Config;
          int Kept, KeptScores, Worst;
          double Mean;
        };
        std::vector<Outcome> outcomes;
        nlohmann::json expanded = nlohmann::json::array();
        for (size_t c = 0; c < configs.size(); ++c)
        {
          Outcome o{ c, 0, 0, 0, 0.0 };
          std::vector<int> perQuery;
          for (const ExpansionOutcome& value : expansion[c][s])
          {
            o.Kept += value.Kept;
            o.KeptScores += value.KeptScores;
            o.Worst = std::max(o.Worst, value.Scored);
            o.Mean += value.Scored / static_cast<double>(nq);
            // Negative: the exhaustive top 10 missed.
            perQuery.push_back((value.Kept ? 1 : -1) * value.Scored);
          }
          outcomes.push_back(o);
          const auto& config = configs[c];
          std::vector<int> keptScores;
          for (const ExpansionOutcome& value : expansion[c][s])
            keptScores.push_back(value.KeptScores);
          expanded.push_back({ { "first", config.First },
            { "seeds", config.Seeds },
            { "size", config.Size },
            { "rounds", config.Rounds },
            { "seed_embedding", options.SeedEmbeddings[config.Mode] },
            { "kept", o.Kept },
            { "kept_nves", o.KeptScores },
            { "mean_scored", o.Mean },
            { "worst_scored", o.Worst },
            { "per_query", perQuery },
            { "per_query_nves_kept", keptScores } });
        }
        row["expansion"] = expanded;
        // The cheapest (by mean entries scored) that keep all queries, and
        // all but one, per seed embedding and criterion.
        for (int criterion = 0; criterion < 2; ++criterion)
        {
          for (int missed = 0; missed < 2; ++missed)
          {
            for (int mode = 0; mode < static_cast<int>(options.SeedEmbeddings.size()); ++mode)
            {
              std::vector<Outcome> keep;
              for (const auto& o : outcomes)
                if (configs[o.Config].Mode == mode &&
                    (criterion ? o.KeptScores : o.Kept) >= nq - missed)
                  keep.push_back(o);
              std::sort(keep.begin(),
                keep.end(),
                [](const Outcome& a, const Outcome& b)
                { return a.Mean != b.Mean ? a.Mean < b.Mean : a.Config < b.Config; });
              std::cout << "    expansion keeping " << (criterion ? "the NVEs of " : "")
                        << nq - missed << " of " << nq << " (seed embedding "
                        << options.SeedEmbeddings[mode] << "): " << keep.size() << " configs";
              for (size_t i = 0; i < std::min<size_t>(5, keep.size()); ++i)
              {
                const auto& config = configs[keep[i].Config];
                std::cout << (i ? "; " : ": ") << "K1 " << config.First << " M " << config.Seeds
                          << " K2 " << config.Size << " R " << config.Rounds << " -> scored mean "
                          << std::fixed << std::setprecision(1) << keep[i].Mean << std::defaultfloat
                          << std::setprecision(6) << " worst " << keep[i].Worst;
              }
              std::cout << "\n";
            }
          }
        }
      }
      rows.push_back(row);
    }
    report[reflect ? "mirrors" : "proper"] = rows;
  }
  report["load_after"] = Load();
  if (!options.Json.empty())
    std::ofstream(options.Json) << report.dump(2) << "\n";
  return 0;
}

// --- ann ------------------------------------------------------------------

double CpuSeconds()
{
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

int Ann(const Options& options)
{
  Collection collection;
  for (const auto& path : options.Indexes)
  {
    if (!ReadCollection(path, collection))
      return 1;
  }
  const Variant v = ParseVariant(Split(options.Variants, ';').front());
  const int n0 = static_cast<int>(collection.Descriptors.size());
  std::vector<float> real;
  int d = 0;
  std::vector<vtkSmartPointer<vtkFloatArray>> queryPoses[2];
  for (int i = 0; i < n0; ++i)
  {
    auto row = Embed(collection.Descriptors[i], v, false, false);
    d = row->GetNumberOfComponents();
    real.insert(real.end(), row->GetPointer(0), row->GetPointer(0) + d);
  }
  std::mt19937_64 random(options.Seed);
  std::vector<int> queryEntries(std::min(n0, options.Queries > 0 ? options.Queries : 50));
  for (int& q : queryEntries)
    q = static_cast<int>(random() % n0);
  for (int q : queryEntries)
    for (int reflect = 0; reflect < 2; ++reflect)
      queryPoses[reflect].push_back(Embed(collection.Descriptors[q], v, true, reflect == 1));
  collection = Collection(); // the descriptors are not needed any more

  // Per-component spread of the real embeddings: the perturbations' scale.
  std::vector<double> mean(d, 0.0), spread(d, 0.0);
  for (int i = 0; i < n0; ++i)
    for (int c = 0; c < d; ++c)
      mean[c] += real[static_cast<size_t>(i) * d + c] / n0;
  for (int i = 0; i < n0; ++i)
    for (int c = 0; c < d; ++c)
      spread[c] += std::pow(real[static_cast<size_t>(i) * d + c] - mean[c], 2) / n0;
  for (double& s : spread)
    s = std::sqrt(s);
  auto vectorAt = [&](long long i, std::mt19937_64& generator, float* out)
  {
    const float* base = real.data() + static_cast<size_t>(i % n0) * d;
    std::normal_distribution<double> gaussian;
    for (int c = 0; c < d; ++c)
    {
      const double value =
        i < n0 ? base[c] : base[c] + PerturbationSigma * spread[c] * gaussian(generator);
      out[c] = static_cast<float>(std::clamp(value, 0.0, 1.0));
    }
  };

  nlohmann::json report;
  report["dimension"] = d;
  report["real_embeddings"] = n0;
  report["perturbation_sigma_of_spread"] = PerturbationSigma;
  std::cout << n0 << " real embeddings of dimension " << d << " (" << v.Name()
            << "), perturbed copies with sigma " << PerturbationSigma
            << " x each component's spread; load " << Load() << "\n";
  const int searchK = 200;
  // Adds `size` vectors in batches of 100000 (as incremental adds would
  // come); an IVF is trained on the first batch.
  auto build = [&](vtkShapeSimEmbeddingIndex* index, long long size)
  {
    std::mt19937_64 generator(options.Seed + 7);
    const long long batch = options.Retrain ? std::max<long long>(1, size) : 100000;
    for (long long first = 0; first < size; first += batch)
    {
      const long long count = std::min(batch, size - first);
      vtkNew<vtkFloatArray> vectors;
      vectors->SetNumberOfComponents(d);
      vectors->SetNumberOfTuples(count);
      vtkNew<vtkIdTypeArray> ids;
      ids->SetNumberOfTuples(count);
      for (long long j = 0; j < count; ++j)
      {
        vectorAt(first + j, generator, vectors->GetPointer(0) + j * d);
        ids->SetValue(j, first + j);
      }
      if (!index->AddVectors(ids, vectors))
        std::exit(1);
    }
  };
  for (const long long size : options.Sizes)
  {
    vtkNew<vtkShapeSimEmbeddingIndex> flat;
    vtkNew<vtkShapeSimEmbeddingIndex> ivf;
    for (const bool approximate : { false, true })
    {
      if (approximate && size < 20000)
        continue; // too few vectors to train the lists
      vtkShapeSimEmbeddingIndex* index = approximate ? ivf.Get() : flat.Get();
      index->Initialize(d);
      index->SetFlatLimit(approximate ? 1 : size + 1);
      index->SetProbes(options.Probes);
      const auto buildStart = Clock::now();
      build(index, size);
      const double buildSeconds = Seconds(buildStart);
      nlohmann::json row;
      row["size"] = size;
      row["kind"] = index->GetIndexKind();
      row["probes"] = options.Probes;
      row["build_seconds"] = buildSeconds;
      row["memory_mb"] = index->GetMemoryBytes() / 1e6;
      std::cout << "size " << size << " " << index->GetIndexKind() << ": built in " << buildSeconds
                << " s, " << index->GetMemoryBytes() / 1e6 << " MB";
      for (int reflect = 0; reflect < 2; ++reflect)
      {
        vtkNew<vtkIdTypeArray> found;
        vtkNew<vtkFloatArray> distances;
        double poses = 0.0;
        const auto start = Clock::now();
        const double cpu0 = CpuSeconds();
        for (auto& rows : queryPoses[reflect])
        {
          index->Search(rows, searchK, found, distances);
          poses += rows->GetNumberOfTuples();
        }
        const double ms = 1e3 * Seconds(start) / queryPoses[reflect].size();
        const double cpuMs = 1e3 * (CpuSeconds() - cpu0) / queryPoses[reflect].size();
        row[reflect ? "query_ms_mirrors" : "query_ms_proper"] = ms;
        row[reflect ? "query_cpu_ms_mirrors" : "query_cpu_ms_proper"] = cpuMs;
        std::cout << "; query (k " << searchK << ", " << poses / queryPoses[reflect].size()
                  << " poses) " << ms << " ms wall, " << cpuMs << " ms CPU";
      }
      if (approximate)
      {
        // The IVF's recall of the flat top K, proper poses.
        double recalled = 0.0;
        for (auto& rows : queryPoses[0])
        {
          vtkNew<vtkIdTypeArray> a, b;
          vtkNew<vtkFloatArray> da, db;
          flat->Search(rows, searchK, a, da);
          ivf->Search(rows, searchK, b, db);
          std::vector<vtkIdType> x(a->GetPointer(0), a->GetPointer(0) + a->GetNumberOfTuples());
          std::vector<vtkIdType> y(b->GetPointer(0), b->GetPointer(0) + b->GetNumberOfTuples());
          std::sort(x.begin(), x.end());
          std::sort(y.begin(), y.end());
          std::vector<vtkIdType> both;
          std::set_intersection(x.begin(), x.end(), y.begin(), y.end(), std::back_inserter(both));
          recalled += static_cast<double>(both.size()) / std::max<size_t>(1, x.size());
        }
        row["recall_of_flat_top_k"] = recalled / queryPoses[0].size();
        std::cout << "; recall of the flat top " << searchK << ": "
                  << recalled / queryPoses[0].size();
      }
      row["peak_rss_mb"] = PeakRssMegabytes();
      row["load"] = Load();
      std::cout << "; peak RSS " << PeakRssMegabytes() << " MB; load " << Load() << std::endl;
      report["sizes"].push_back(row);
    }
  }
  if (!options.Json.empty())
    std::ofstream(options.Json) << report.dump(2) << "\n";
  return 0;
}
}

// --- search ---------------------------------------------------------------

int Search(const Options& options)
{
  const std::string path = options.Indexes.front();
  {
    vtkNew<vtkShapeSimShapeIndex> index;
    vtkNew<vtkShapeSimErrorObserver> indexErrors;
    indexErrors->ObserveErrorsOf(index);
    vtkNew<vtkIdTypeArray> ids;
    vtkNew<vtkFloatArray> vectors;
    if (!index->Open(path, false))
    {
      std::cerr << path << ": " << indexErrors->GetLastError() << "\n";
      return 1;
    }
    if (index->ReadEmbeddings(ids, vectors) != 1)
    {
      std::cout << "no embeddings ("
                << (*index->GetEmbeddingsNote() ? std::string(index->GetEmbeddingsNote())
                                                : indexErrors->GetLastError())
                << "): filling them, load " << Load() << std::endl;
      const auto start = Clock::now();
      const double cpu = CpuSeconds();
      if (!index->Open(path, true) || !index->Begin() || !index->Commit())
      {
        std::cerr << path << ": " << indexErrors->GetLastError() << "\n";
        return 1;
      }
      std::cout << "filled in " << Seconds(start) << " s wall, " << CpuSeconds() - cpu
                << " s CPU, load " << Load() << std::endl;
    }
  }
  vtkNew<vtkShapeSimShardedIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  index->AddFileName(path.c_str());
  vtkNew<vtkTable> entries;
  if (!index->OpenForReading() || !index->ReadEntries(entries))
  {
    std::cerr << indexErrors->GetLastError() << "\n";
    return 1;
  }
  const long long n = entries->GetNumberOfRows();
  std::mt19937_64 random(options.Seed);
  std::vector<long long> queries(n);
  std::iota(queries.begin(), queries.end(), 0LL);
  std::shuffle(queries.begin(), queries.end(), random);
  queries.resize(std::min<long long>(n, options.Queries > 0 ? options.Queries : 20));
  nlohmann::json report;
  report["entries"] = n;
  report["queries"] = queries.size();
  report["load_before"] = Load();
  std::cout << n << " entries, " << queries.size() << " queries, load " << Load() << std::endl;
  // The query descriptors: the stored ones (all read once, the rest dropped).
  std::vector<vtkSmartPointer<vtkImageData>> queryDescriptors;
  {
    vtkNew<vtkTable> all;
    vtkNew<vtkMultiBlockDataSet> descriptors;
    if (!index->ReadEntries(all, descriptors))
    {
      std::cerr << indexErrors->GetLastError() << "\n";
      return 1;
    }
    for (long long q : queries)
      queryDescriptors.emplace_back(
        vtkImageData::SafeDownCast(descriptors->GetBlock(static_cast<unsigned int>(q))));
  }
  // The exhaustive results computed earlier for these queries, if any.
  nlohmann::json truth;
  bool truthChanged = false;
  if (!options.Truth.empty())
  {
    std::ifstream in(options.Truth);
    if (in)
    {
      try
      {
        in >> truth;
      }
      catch (const std::exception& e)
      {
        std::cerr << options.Truth << ": not a truth file (" << e.what() << ")\n";
        return 1;
      }
      if (!truth.is_object() || truth.value("entries", -1LL) != n ||
          truth.value("seed", 0ULL) != options.Seed ||
          truth.value("queries", nlohmann::json()) != nlohmann::json(queries))
      {
        std::cerr << options.Truth << ": holds the exhaustive results of other queries (entries, "
                  << "seed or query ids differ from this run's): give another file\n";
        return 1;
      }
    }
    else
    {
      truth = {
        { "index", path }, { "entries", n }, { "seed", options.Seed }, { "queries", queries }
      };
    }
  }
  for (int reflect = 0; reflect < 2; ++reflect)
  {
    if (options.Reflection != "both" && (options.Reflection == "mirrors") != (reflect == 1))
      continue;
    const char* setting = reflect ? "mirrors" : "proper";
    // One object per query: the top 11 paths and NVEs, CPU and wall seconds.
    nlohmann::json known;
    if (truth.is_object() && truth.contains(setting))
    {
      known = truth[setting];
      bool valid = known.is_array() && known.size() == queries.size();
      for (size_t qi = 0; valid && qi < known.size(); ++qi)
      {
        const auto& q = known[qi];
        valid = q.is_object() && q.contains("paths") && q["paths"].is_array() &&
                q.contains("nves") && q["nves"].is_array() &&
                q["paths"].size() == q["nves"].size() && q["paths"].size() >= 2 &&
                q.contains("cpu_s") && q.contains("wall_s") && q.contains("scored");
      }
      if (!valid)
      {
        std::cerr << options.Truth << ": its \"" << setting << "\" results are not one object "
                  << "(paths, nves, cpu_s, wall_s, scored) per query\n";
        return 1;
      }
      std::cout << "exhaustive results (" << setting << ") read from " << options.Truth
                << std::endl;
    }
    nlohmann::json computed = nlohmann::json::array();
    nlohmann::json defaults = nlohmann::json::array();
    // sameNves: the same 11 NVEs in order (the entries may differ among
    // exact NVE ties, which the scan orders by position).
    int same = 0, sameTop1 = 0, sameNves = 0;
    double seconds[2] = { 0, 0 }, cpu[2] = { 0, 0 };
    double scored[2] = { 0, 0 };
    for (size_t qi = 0; qi < queries.size(); ++qi)
    {
      std::vector<std::string> top[2];
      std::vector<double> nves[2];
      double nve1[2] = { 0, 0 };
      for (int exhaustive = 1; exhaustive >= 0; --exhaustive)
      {
        if (exhaustive == 1 && !known.is_null())
        {
          const auto& q = known[qi];
          for (size_t r = 1; r < q["paths"].size(); ++r)
            top[1].push_back(q["paths"][r].get<std::string>());
          for (const auto& nve : q["nves"])
            nves[1].push_back(nve.get<double>());
          nve1[1] = q["nves"][1].get<double>();
          cpu[1] += q["cpu_s"].get<double>();
          seconds[1] += q["wall_s"].get<double>();
          scored[1] += q["scored"].get<double>();
          continue;
        }
        vtkNew<vtkShapeSimIndexSearch> search;
        search->SetIndex(index);
        search->SetNumberOfResults(11);
        search->SetExhaustive(exhaustive == 1);
        search->SetShortlistSize(options.Shortlist);
        search->GetMatcher()->SetAllowReflection(reflect == 1);
        search->SetInputData(queryDescriptors[qi]);
        const auto start = Clock::now();
        const double c0 = CpuSeconds();
        search->Update();
        const double queryCpu = CpuSeconds() - c0, queryWall = Seconds(start);
        cpu[exhaustive] += queryCpu;
        seconds[exhaustive] += queryWall;
        vtkTable* results = search->GetOutput();
        if (search->GetErrorCode() != 0 || results->GetNumberOfRows() < 2)
        {
          std::cerr << "search failed\n";
          return 1;
        }
        const double entriesScored =
          results->GetFieldData()->GetArray("EntriesScored")->GetTuple1(0);
        scored[exhaustive] += entriesScored;
        auto* paths = vtkStringArray::SafeDownCast(results->GetColumnByName("path"));
        nlohmann::json row = { { "paths", nlohmann::json::array() },
          { "nves", nlohmann::json::array() },
          { "cpu_s", queryCpu },
          { "wall_s", queryWall },
          { "scored", entriesScored } };
        for (vtkIdType r = 0; r < results->GetNumberOfRows(); ++r)
        {
          row["paths"].push_back(paths->GetValue(r));
          row["nves"].push_back(results->GetValueByName(r, "nve").ToDouble());
          nves[exhaustive].push_back(results->GetValueByName(r, "nve").ToDouble());
          if (r > 0)
            top[exhaustive].push_back(paths->GetValue(r));
        }
        nve1[exhaustive] = results->GetValueByName(1, "nve").ToDouble();
        (exhaustive ? computed : defaults).push_back(row);
      }
      sameTop1 += top[0].front() == top[1].front() && nve1[0] == nve1[1];
      sameNves += nves[0] == nves[1];
      same += std::set<std::string>(top[0].begin(), top[0].end()) ==
                std::set<std::string>(top[1].begin(), top[1].end()) &&
              top[0].front() == top[1].front();
      std::cout << "  query " << qi + 1 << " of " << queries.size() << " done, load " << Load()
                << std::endl;
      if (top[0] != top[1])
      {
        std::cout << "  query " << queries[qi] << (reflect ? " (mirrors)" : "")
                  << ": default top 10 differs from the exhaustive one\n";
      }
    }
    if (truth.is_object() && known.is_null())
    {
      truth[setting] = computed;
      truthChanged = true;
    }
    const double nq = static_cast<double>(queries.size());
    std::cout << "reflection " << (reflect ? "allowed" : "not allowed")
              << ": same top 10 and top 1 " << same << " / " << queries.size() << " (top 1 alone "
              << sameTop1 << ", the same 11 NVEs " << sameNves << "); exhaustive"
              << (known.is_null() ? "" : " (from the truth file)") << " " << seconds[1] / nq
              << " s wall, " << cpu[1] / nq << " s CPU per query (" << scored[1] / nq
              << " entries scored); default " << seconds[0] / nq << " s wall, " << cpu[0] / nq
              << " s CPU (" << scored[0] / nq << " scored); load " << Load() << std::endl;
    report[setting] = { { "same_top10_and_top1", same },
      { "same_top1", sameTop1 },
      { "same_nves", sameNves },
      { "exhaustive_wall_s", seconds[1] / nq },
      { "exhaustive_cpu_s", cpu[1] / nq },
      { "exhaustive_from_truth_file", !known.is_null() },
      { "default_wall_s", seconds[0] / nq },
      { "default_cpu_s", cpu[0] / nq },
      { "default_scored", scored[0] / nq },
      { "default_results", defaults } };
  }
  if (truthChanged)
  {
    // Written whole to a temporary name, then renamed: never half a file.
    const std::string temporary = options.Truth + ".tmp";
    {
      std::ofstream out(temporary);
      out << truth.dump(1) << "\n";
      if (!out.flush())
      {
        std::cerr << temporary << ": cannot write the truth file\n";
        return 1;
      }
    }
    if (std::rename(temporary.c_str(), options.Truth.c_str()) != 0)
    {
      std::cerr << options.Truth << ": cannot write the truth file\n";
      std::remove(temporary.c_str());
      return 1;
    }
    std::cout << "exhaustive results written to " << options.Truth << std::endl;
  }
  report["load_after"] = Load();
  if (!options.Json.empty())
    std::ofstream(options.Json) << report.dump(2) << "\n";
  return 0;
}

// --- scale ----------------------------------------------------------------

double ProcessCpuSeconds()
{
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double Median(std::vector<double> values)
{
  if (values.empty())
    return 0.0;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double Mean(const std::vector<double>& values)
{
  return values.empty() ? 0.0
                        : std::accumulate(values.begin(), values.end(), 0.0) /
                            static_cast<double>(values.size());
}

// The searches of one index, in this (child) process: its peak RSS is the
// search's alone.
int ScaleSearch(const Options& options)
{
  vtkNew<vtkShapeSimShardedIndex> queries;
  vtkNew<vtkShapeSimErrorObserver> queryErrors;
  queryErrors->ObserveErrorsOf(queries);
  queries->AddFileName(options.QueryIndex.c_str());
  vtkNew<vtkTable> queryEntries;
  vtkNew<vtkMultiBlockDataSet> descriptors;
  if (!queries->OpenForReading() || !queries->ReadEntries(queryEntries, descriptors))
  {
    std::cerr << options.QueryIndex << ": " << queryErrors->GetLastError() << "\n";
    return 1;
  }
  queries->Close();
  const double rssBefore = PeakRssMegabytes();
  vtkNew<vtkShapeSimShardedIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  index->AddFileName(options.Indexes.front().c_str());
  if (!index->OpenForReading())
  {
    std::cerr << indexErrors->GetLastError() << "\n";
    return 1;
  }
  nlohmann::json out;
  out["label"] = options.Label;
  out["load_before"] = Load();
  for (int reflect = 0; reflect < 2; ++reflect)
  {
    nlohmann::json rows = nlohmann::json::array();
    for (unsigned int q = 0; q < descriptors->GetNumberOfBlocks(); ++q)
    {
      nlohmann::json row;
      for (int exhaustive = 0; exhaustive < (options.Exhaustive ? 2 : 1); ++exhaustive)
      {
        vtkNew<vtkShapeSimIndexSearch> search;
        search->SetIndex(index);
        search->SetNumberOfResults(11);
        search->SetExhaustive(exhaustive == 1);
        search->SetProbes(options.Probes);
        search->SetShortlistSize(options.Shortlist);
        search->GetMatcher()->SetAllowReflection(reflect == 1);
        search->SetInputData(vtkImageData::SafeDownCast(descriptors->GetBlock(q)));
        const auto start = Clock::now();
        const double cpu = ProcessCpuSeconds();
        search->Update();
        const double wall = Seconds(start), used = ProcessCpuSeconds() - cpu;
        vtkTable* results = search->GetOutput();
        if (search->GetErrorCode() != 0 || results->GetNumberOfRows() < 2)
        {
          std::cerr << "search failed: " << indexErrors->GetLastError() << "\n";
          return 1;
        }
        auto* paths = vtkStringArray::SafeDownCast(results->GetColumnByName("path"));
        std::vector<std::string> top;
        for (vtkIdType r = 0; r < results->GetNumberOfRows(); ++r)
          top.push_back(paths->GetValue(r));
        vtkFieldData* fd = results->GetFieldData();
        if (exhaustive)
        {
          row["exhaustive_top"] = top;
          row["exhaustive_wall_s"] = wall;
          row["exhaustive_cpu_s"] = used;
          continue;
        }
        row["top"] = top;
        row["nve1"] = results->GetValueByName(1, "nve").ToDouble();
        row["wall_s"] = wall;
        row["cpu_s"] = used;
        vtkDataArray* seconds = fd->GetArray("PrefilterSeconds");
        for (int c = 0; c < 4; ++c)
          row[std::vector<const char*>{
            "ann_wall_s", "ann_cpu_s", "rerank_wall_s", "rerank_cpu_s" }[c]] =
            seconds ? seconds->GetComponent(0, c) : -1.0;
        row["embeddings_compared"] = fd->GetArray("EmbeddingsCompared")
                                       ? fd->GetArray("EmbeddingsCompared")->GetTuple1(0)
                                       : -1.0;
        row["lists_probed"] =
          fd->GetArray("ListsProbed") ? fd->GetArray("ListsProbed")->GetTuple1(0) : -1.0;
        row["scored"] = fd->GetArray("EntriesScored")->GetTuple1(0);
      }
      rows.push_back(row);
    }
    out[reflect ? "mirrors" : "proper"] = rows;
  }
  out["peak_rss_mb"] = PeakRssMegabytes();
  out["peak_rss_queries_mb"] = rssBefore;
  out["load_after"] = Load();
  std::cout << out.dump() << std::endl;
  return 0;
}

bool Sql(sqlite3* db, const std::string& sql)
{
  char* message = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK)
  {
    std::cerr << "SQL failed (" << (message ? message : "?") << "): " << sql.substr(0, 200) << "\n";
    sqlite3_free(message);
    return false;
  }
  return true;
}

std::string Quoted(const std::string& text)
{
  std::string q = "'";
  for (char c : text)
    q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

// An empty index of the lattice, published.
bool CreateEmpty(const std::string& path, int resolution, int bins)
{
  std::remove(path.c_str());
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(index);
  if (!index->Create(path, resolution, bins) || !index->Commit())
  {
    std::cerr << path << ": " << errors->GetLastError() << "\n";
    return false;
  }
  return true;
}

// Rows copied by SQL keep their codes blobs as the source coded them, so the
// copy takes the source's format version too (this program reads every
// version; the first writer would re-code them).
const char* const SourceVersion = "UPDATE main.meta SET value = (SELECT value FROM src.meta WHERE"
                                  " key = 'version') WHERE key = 'version'";

const char* const RowColumns =
  "path, key, hash, volume, nx, ny, nz, canonical, moments, occupied, codes, codes_size";

// An index at `path` of the rows of `source` at the given positions
// (1-based, in row order), with their embeddings, in the source's row order.
bool CopyRows(const std::string& source,
  const std::vector<long long>& positions,
  int resolution,
  int bins,
  const std::string& path)
{
  if (!CreateEmpty(path, resolution, bins))
    return false;
  sqlite3* q = nullptr;
  sqlite3_open_v2(path.c_str(), &q, SQLITE_OPEN_READWRITE, nullptr);
  std::string ids;
  for (long long position : positions)
    ids += (ids.empty() ? "" : ",") + std::to_string(position);
  const bool ok =
    Sql(q, "ATTACH DATABASE " + Quoted(source) + " AS src") && Sql(q, SourceVersion) &&
    Sql(q,
      std::string("INSERT INTO shapes(") + RowColumns + ") SELECT " + RowColumns +
        " FROM (SELECT *, row_number() OVER (ORDER BY id) AS position FROM src.shapes)"
        " WHERE position IN (" +
        ids + ") ORDER BY id") &&
    Sql(q,
      "INSERT INTO embeddings(id, vector) SELECT m.id, e.vector FROM main.shapes m JOIN"
      " src.shapes s ON s.key = m.key JOIN src.embeddings e ON e.id = s.id");
  sqlite3_close_v2(q);
  return ok;
}

int Scale(const Options& options)
{
  const std::string source = options.Indexes.front();
  sqlite3* src = nullptr;
  if (sqlite3_open_v2(source.c_str(), &src, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
  {
    std::cerr << source << ": cannot open\n";
    return 1;
  }
  int resolution = 0, bins = 0, d = 0;
  std::vector<float> real;
  {
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(src, "SELECT key, value FROM meta", -1, &st, nullptr);
    while (st && sqlite3_step(st) == SQLITE_ROW)
    {
      const std::string key = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
      if (key == "resolution")
        resolution = sqlite3_column_int(st, 1);
      else if (key == "bins")
        bins = sqlite3_column_int(st, 1);
    }
    sqlite3_finalize(st);
    // The real embeddings in row order, one per shape.
    sqlite3_prepare_v2(src,
      "SELECT e.vector FROM shapes s JOIN embeddings e ON e.id = s.id ORDER BY s.id",
      -1,
      &st,
      nullptr);
    while (st && sqlite3_step(st) == SQLITE_ROW)
    {
      d = sqlite3_column_bytes(st, 0) / 4;
      const float* v = static_cast<const float*>(sqlite3_column_blob(st, 0));
      real.insert(real.end(), v, v + d);
    }
    sqlite3_finalize(st);
  }
  sqlite3_close_v2(src);
  const long long n0 = d > 0 ? static_cast<long long>(real.size()) / d : 0;
  if (n0 == 0 || resolution == 0)
  {
    std::cerr << source << ": no embeddings (an index of format 2 or 3 with them is needed)\n";
    return 1;
  }
  std::vector<double> mean(d, 0.0), spread(d, 0.0);
  for (long long i = 0; i < n0; ++i)
    for (int c = 0; c < d; ++c)
      mean[c] += real[i * d + c] / static_cast<double>(n0);
  for (long long i = 0; i < n0; ++i)
    for (int c = 0; c < d; ++c)
      spread[c] += std::pow(real[i * d + c] - mean[c], 2) / static_cast<double>(n0);
  for (double& s : spread)
    s = std::sqrt(s);

  // The queries: Q random real entries, in an index of their own.
  std::mt19937_64 random(options.Seed);
  std::vector<long long> order(n0);
  std::iota(order.begin(), order.end(), 1LL);
  std::shuffle(order.begin(), order.end(), random);
  order.resize(std::min<long long>(n0, options.Queries > 0 ? options.Queries : 10));
  const std::string queryIndex = options.Work + "/scale-queries.db";
  if (!CopyRows(source, order, resolution, bins, queryIndex))
    return 1;
  nlohmann::json report;
  report["source"] = source;
  report["real_entries"] = n0;
  report["queries"] = order.size();
  report["probes"] = options.Probes;
  report["perturbation_sigma_of_spread"] = PerturbationSigma;
  std::cout << source << ": " << n0 << " real entries (resolution " << resolution << "), "
            << order.size() << " queries, probes " << options.Probes << ", load " << Load()
            << std::endl;

  for (long long n : options.Sizes)
  {
    nlohmann::json entry;
    entry["entries"] = n;
    const std::string path = options.Work + "/scale-" + std::to_string(n) + ".db";
    // Build: the rows and their copies by SQL, the embeddings by row id.
    {
      if (!CreateEmpty(path, resolution, bins))
        return 1;
      const auto start = Clock::now();
      const double cpu = ProcessCpuSeconds();
      sqlite3* db = nullptr;
      sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr);
      bool ok = Sql(db, "PRAGMA journal_mode=OFF; PRAGMA synchronous=OFF;") &&
                Sql(db, "ATTACH DATABASE " + Quoted(source) + " AS src") &&
                Sql(db, SourceVersion) && Sql(db, "BEGIN");
      for (long long copy = 0; ok && copy * n0 < n; ++copy)
      {
        const long long count = std::min(n0, n - copy * n0);
        const std::string tag = copy == 0 ? "" : " || '#copy" + std::to_string(copy) + "'";
        ok = Sql(db,
          std::string("INSERT INTO shapes(") + RowColumns + ") SELECT path" + tag + ", key" + tag +
            ", hash, volume, nx, ny, nz, canonical, moments, occupied, codes, codes_size FROM"
            " src.shapes ORDER BY id LIMIT " +
            std::to_string(count));
      }
      sqlite3_stmt* insert = nullptr;
      ok = ok && sqlite3_prepare_v2(
                   db, "INSERT INTO embeddings(id, vector) VALUES(?, ?)", -1, &insert, nullptr) ==
                   SQLITE_OK;
      std::mt19937_64 generator(options.Seed + 7);
      std::normal_distribution<double> gaussian;
      std::vector<float> v(d);
      for (long long i = 0; ok && i < n; ++i)
      {
        const float* base = real.data() + (i % n0) * d;
        for (int c = 0; c < d; ++c)
        {
          const double value =
            i < n0 ? base[c] : base[c] + PerturbationSigma * spread[c] * gaussian(generator);
          v[c] = static_cast<float>(std::clamp(value, 0.0, 1.0));
        }
        sqlite3_reset(insert);
        sqlite3_bind_int64(insert, 1, i + 1);
        sqlite3_bind_blob(insert, 2, v.data(), 4 * d, SQLITE_STATIC);
        ok = sqlite3_step(insert) == SQLITE_DONE;
      }
      sqlite3_finalize(insert);
      ok = ok && Sql(db, "COMMIT");
      sqlite3_close_v2(db);
      if (!ok)
        return 1;
      entry["build_wall_s"] = Seconds(start);
      entry["build_cpu_s"] = ProcessCpuSeconds() - cpu;
      std::ifstream file(path, std::ios::binary | std::ios::ate);
      entry["file_bytes"] = static_cast<long long>(file.tellg());
      std::cout << n << " entries built: " << Seconds(start) << " s wall, "
                << entry["file_bytes"].get<long long>() / 1e9 << " GB, load " << Load()
                << std::endl;
    }
    const auto child = [&](const std::string& label, nlohmann::json& into, int probes)
    {
      const std::string output =
        options.Work + "/scale-" + std::to_string(n) + "-" + label + ".json";
      if (label == "flat" && options.NoFlat)
      {
        std::ifstream in(output);
        if (!in)
          return false;
        into = nlohmann::json::parse(in);
        return true;
      }
      const std::string command =
        Quoted(options.Self) + " scale-search --index " + Quoted(path) + " --query-index " +
        Quoted(queryIndex) + " --probes " + std::to_string(probes) + " --shortlist " +
        std::to_string(options.Shortlist) + " --label " + label +
        (n == options.ExhaustiveAt && label == "lists" ? " --exhaustive" : "") + " > " +
        Quoted(output);
      if (std::system(command.c_str()) != 0)
      {
        std::cerr << "failed: " << command << "\n";
        return false;
      }
      std::ifstream in(output);
      into = nlohmann::json::parse(in);
      return true;
    };
    nlohmann::json flat, lists;
    if (!child("flat", flat, options.Probes))
      return 1;
    // The lists, trained by a writer (whatever the size: ListThreshold 1).
    {
      vtkNew<vtkShapeSimShapeIndex> writer;
      vtkNew<vtkShapeSimErrorObserver> errors;
      errors->ObserveErrorsOf(writer);
      writer->SetListThreshold(1);
      const auto start = Clock::now();
      const double cpu = ProcessCpuSeconds();
      if (!writer->Open(path, true) || !writer->Begin())
      {
        std::cerr << path << ": " << errors->GetLastError() << "\n";
        return 1;
      }
      const double beginWall = Seconds(start), beginCpu = ProcessCpuSeconds() - cpu;
      const auto trainStart = Clock::now();
      const double trainCpu = ProcessCpuSeconds();
      if (!writer->Commit())
      {
        std::cerr << path << ": " << errors->GetLastError() << "\n";
        return 1;
      }
      entry["begin_wall_s"] = beginWall;
      entry["begin_cpu_s"] = beginCpu;
      entry["train_wall_s"] = Seconds(trainStart);
      entry["train_cpu_s"] = ProcessCpuSeconds() - trainCpu;
      std::cout << n << " entries: writer's Begin (integrity check) " << beginWall
                << " s wall, Commit (training the lists) " << entry["train_wall_s"].get<double>()
                << " s wall, " << entry["train_cpu_s"].get<double>() << " s CPU, load " << Load()
                << std::endl;
    }
    if (!child("lists", lists, options.Probes))
      return 1;
    for (int probes : options.MoreProbes)
    {
      nlohmann::json more;
      if (!child("lists-p" + std::to_string(probes), more, probes))
        return 1;
      for (const char* setting : { "proper", "mirrors" })
      {
        int same = 0;
        std::vector<double> wall, cpu, ann, compared;
        for (size_t q = 0; q < more[setting].size(); ++q)
        {
          const auto x = flat[setting][q]["top"].get<std::vector<std::string>>();
          const auto y = more[setting][q]["top"].get<std::vector<std::string>>();
          same +=
            x.size() == y.size() && x.size() > 1 && x[1] == y[1] &&
            std::set<std::string>(x.begin(), x.end()) == std::set<std::string>(y.begin(), y.end());
          wall.push_back(more[setting][q]["wall_s"].get<double>());
          cpu.push_back(more[setting][q]["cpu_s"].get<double>());
          ann.push_back(more[setting][q]["ann_cpu_s"].get<double>());
          compared.push_back(more[setting][q]["embeddings_compared"].get<double>());
        }
        entry["probes_" + std::to_string(probes)][setting] = { { "same_top10_as_flat", same },
          { "wall_s", Median(wall) },
          { "cpu_s", Median(cpu) },
          { "ann_cpu_s", Median(ann) },
          { "embeddings_compared", Median(compared) } };
        std::cout << n << " " << setting << ", probes " << probes << ": " << Median(wall)
                  << " s wall / " << Median(cpu) << " s CPU per query (ANN CPU " << Median(ann)
                  << "), " << Median(compared) << " embeddings compared (medians); same top 10 as"
                  << " flat " << same << " / " << more[setting].size() << "; load " << Load()
                  << std::endl;
      }
    }
    entry["flat"] = flat;
    entry["lists"] = lists;
    for (const char* setting : { "proper", "mirrors" })
    {
      const auto& a = flat[setting];
      const auto& b = lists[setting];
      int sameAsFlat = 0, sameAsExhaustive = 0, exhaustiveCount = 0;
      std::map<std::string, std::vector<double>> values[2];
      for (size_t q = 0; q < a.size(); ++q)
      {
        const auto top = [](const nlohmann::json& row, const char* name)
        { return row[name].get<std::vector<std::string>>(); };
        const auto same = [](std::vector<std::string> x, std::vector<std::string> y)
        {
          // The query's own entry, then its top 10: the same 10 and the same top 1.
          return x.size() == y.size() && x.size() > 1 && x[1] == y[1] &&
                 std::set<std::string>(x.begin(), x.end()) ==
                   std::set<std::string>(y.begin(), y.end());
        };
        sameAsFlat += same(top(a[q], "top"), top(b[q], "top"));
        if (b[q].contains("exhaustive_top"))
        {
          ++exhaustiveCount;
          sameAsExhaustive += same(top(b[q], "top"), top(b[q], "exhaustive_top"));
        }
        for (int k = 0; k < 2; ++k)
        {
          const auto& row = k ? b[q] : a[q];
          for (const char* name : { "wall_s",
                 "cpu_s",
                 "ann_wall_s",
                 "ann_cpu_s",
                 "rerank_wall_s",
                 "rerank_cpu_s",
                 "embeddings_compared",
                 "lists_probed" })
            values[k][name].push_back(row[name].get<double>());
          if (row.contains("exhaustive_wall_s"))
          {
            values[k]["exhaustive_wall_s"].push_back(row["exhaustive_wall_s"].get<double>());
            values[k]["exhaustive_cpu_s"].push_back(row["exhaustive_cpu_s"].get<double>());
          }
        }
      }
      nlohmann::json summary;
      for (int k = 0; k < 2; ++k)
        for (const auto& v : values[k])
          summary[k ? "lists" : "flat"][v.first] = { { "mean", Mean(v.second) },
            { "median", Median(v.second) },
            { "max", *std::max_element(v.second.begin(), v.second.end()) } };
      summary["lists_same_top10_as_flat"] = sameAsFlat;
      summary["lists_same_top10_as_exhaustive"] = sameAsExhaustive;
      summary["exhaustive_queries"] = exhaustiveCount;
      entry[std::string("summary_") + setting] = summary;
      std::cout << std::fixed << std::setprecision(3) << n << " " << setting << ": flat "
                << Median(values[0]["wall_s"]) << " s wall / " << Median(values[0]["cpu_s"])
                << " s CPU per query (ANN " << Median(values[0]["ann_wall_s"]) << " / "
                << Median(values[0]["ann_cpu_s"]) << ", re-rank "
                << Median(values[0]["rerank_wall_s"]) << " / " << Median(values[0]["rerank_cpu_s"])
                << "); lists " << Median(values[1]["wall_s"]) << " / " << Median(values[1]["cpu_s"])
                << " (ANN " << Median(values[1]["ann_wall_s"]) << " / "
                << Median(values[1]["ann_cpu_s"]) << ", re-rank "
                << Median(values[1]["rerank_wall_s"]) << " / " << Median(values[1]["rerank_cpu_s"])
                << "), " << Median(values[1]["embeddings_compared"]) << " embeddings compared, "
                << Median(values[1]["lists_probed"]) << " lists probed (medians); same top 10 as "
                << "flat " << sameAsFlat << " / " << a.size();
      if (exhaustiveCount)
        std::cout << ", as exhaustive " << sameAsExhaustive << " / " << exhaustiveCount;
      std::cout << "; peak RSS flat " << flat["peak_rss_mb"].get<double>() << " MB, lists "
                << lists["peak_rss_mb"].get<double>() << " MB; load " << Load() << std::endl;
      std::cout.unsetf(std::ios::floatfield);
    }
    report["sizes"].push_back(entry);
    if (!options.Json.empty())
      std::ofstream(options.Json) << report.dump(2) << "\n";
    if (!options.Keep)
      std::remove(path.c_str());
  }
  std::remove(queryIndex.c_str());
  return 0;
}

// --- growth-stream --------------------------------------------------------

// `growth` for an index too large to hold every descriptor in memory (10^5
// entries at resolution 16 would take ~10-20 GB there): the same queries
// (the first Q of the same random order), the same subsets, the same K
// needed, but the exact scores from the exhaustive search itself
// (vtkShapeSimIndexSearch, Exhaustive, every entry returned: its streaming
// scan decodes each entry for each query), the embeddings the stored ones
// (ReadEmbeddings), and only the queries' descriptors in memory (copied into
// an index of their own, DIR/growth-queries.db). The exact scores are kept in
// -o DIR under growth's names, so `growth` on a smaller index and this mode
// read the same files' format.
int GrowthStreamed(const Options& options)
{
  const std::string source = options.Indexes.front();
  vtkNew<vtkShapeSimShapeIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  vtkNew<vtkIdTypeArray> rowIds;
  vtkNew<vtkFloatArray> stored;
  if (!index->Open(source, false) || index->ReadEmbeddings(rowIds, stored) != 1)
  {
    std::cerr << source << ": " << indexErrors->GetLastError() << index->GetEmbeddingsNote()
              << "\n";
    return 1;
  }
  const int resolution = index->GetResolution(), bins = index->GetNumberOfBins();
  const int n = static_cast<int>(rowIds->GetNumberOfTuples());
  index->Close();
  if (options.Output.empty())
  {
    std::cerr << "growth-stream needs -o DIR (the exact scores and the queries' index)\n";
    return 2;
  }
  GrowthPlan plan;
  if (!PlanGrowth(n, options, plan))
    return 2;
  const std::vector<int>&order = plan.Order, &position = plan.Position;
  const std::vector<long long>& sizes = plan.Sizes;
  const int nq = plan.Queries;
  // The queries' rows in an index of their own, in the source's row order.
  std::vector<int> queries(order.begin(), order.begin() + nq);
  std::vector<int> byRow(queries);
  std::sort(byRow.begin(), byRow.end());
  const std::string queryIndex = options.Output + "/growth-queries.db";
  std::vector<long long> positions;
  for (int e : byRow)
    positions.push_back(e + 1);
  if (!CopyRows(source, positions, resolution, bins, queryIndex))
    return 1;
  Collection queryShapes;
  if (!ReadCollection(queryIndex, queryShapes) ||
      static_cast<int>(queryShapes.Descriptors.size()) != nq)
  {
    std::cerr << queryIndex << ": not the " << nq << " queries\n";
    return 1;
  }
  std::map<int, vtkImageData*> descriptorOf;
  for (int r = 0; r < nq; ++r)
    descriptorOf[byRow[r]] = queryShapes.Descriptors[r];
  // The stored embeddings, ids = positions in the index.
  vtkNew<vtkShapeSimEmbeddingIndex> ann;
  vtkNew<vtkIdTypeArray> ids;
  ids->SetNumberOfTuples(n);
  for (int i = 0; i < n; ++i)
    ids->SetValue(i, i);
  if (!ann->Initialize(stored->GetNumberOfComponents()) || !ann->AddVectors(ids, stored))
    return 1;
  Variant v;
  {
    vtkNew<vtkShapeSimShapeEmbedding> defaults;
    defaults->GetGridSize(v.Grid);
    v.Cell = defaults->GetCellSize();
    v.Channels = defaults->GetChannels();
  }
  vtkNew<vtkShapeSimShardedIndex> sharded;
  vtkNew<vtkShapeSimErrorObserver> shardedErrors;
  shardedErrors->ObserveErrorsOf(sharded);
  sharded->AddFileName(source.c_str());
  if (!sharded->OpenForReading())
  {
    std::cerr << shardedErrors->GetLastError() << "\n";
    return 1;
  }
  nlohmann::json report;
  report["entries"] = n;
  report["queries"] = nq;
  report["embedding"] = v.Name() + " (stored)";
  report["sizes"] = sizes;
  report["load_before"] = Load();
  std::cout << n << " entries, " << nq << " queries, stored embedding " << v.Name() << ", subsets "
            << nlohmann::json(sizes).dump() << ", load " << Load() << std::endl;
  const bool settings[2] = { options.Reflection != "mirrors", options.Reflection != "proper" };
  for (int reflect = 0; reflect < 2; ++reflect)
  {
    if (!settings[reflect])
      continue;
    std::vector<std::vector<ShortlistNeeded>> needed(
      sizes.size(), std::vector<ShortlistNeeded>(nq));
    const auto start = Clock::now();
    int reused = 0;
    double exactCpu = 0.0;
    for (int qi = 0; qi < nq; ++qi)
    {
      const int q = order[qi];
      std::vector<double> scores(n, 1e300);
      const std::string cache = options.Output + "/" + std::to_string(n) + "-" + std::to_string(q) +
                                (reflect ? "-mirrors" : "-proper") + ".f64";
      std::ifstream cached(cache, std::ios::binary);
      if (cached && cached.read(reinterpret_cast<char*>(scores.data()), n * sizeof(double)) &&
          cached.gcount() == static_cast<std::streamsize>(n * sizeof(double)))
      {
        ++reused;
      }
      else
      {
        vtkNew<vtkShapeSimIndexSearch> search;
        search->SetIndex(sharded);
        search->SetNumberOfResults(n);
        search->SetExhaustive(true);
        search->GetMatcher()->SetAllowReflection(reflect == 1);
        search->SetInputData(descriptorOf[q]);
        const double cpu = ProcessCpuSeconds();
        search->Update();
        exactCpu += ProcessCpuSeconds() - cpu;
        vtkTable* results = search->GetOutput();
        if (search->GetErrorCode() != 0 || results->GetNumberOfRows() != n)
        {
          std::cerr << "exhaustive search failed: " << shardedErrors->GetLastError() << "\n";
          return 1;
        }
        for (vtkIdType r = 0; r < n; ++r)
        {
          const long long e = results->GetValueByName(r, "entry").ToTypeInt64();
          if (e >= 0 && e < n)
            scores[e] = results->GetValueByName(r, "nve").ToDouble();
        }
        scores[q] = 1e300;
        std::ofstream(cache, std::ios::binary)
          .write(reinterpret_cast<const char*>(scores.data()), n * sizeof(double));
      }
      auto poses = Embed(descriptorOf[q], v, true, reflect == 1);
      vtkNew<vtkIdTypeArray> found;
      vtkNew<vtkFloatArray> distances;
      if (!ann->Search(poses, n, found, distances) || found->GetNumberOfTuples() != n)
      {
        std::cerr << "embedding search failed\n";
        return 1;
      }
      std::vector<int> byEmbedding(n);
      for (int j = 0; j < n; ++j)
        byEmbedding[j] = static_cast<int>(found->GetValue(j));
      std::vector<int> exact(n);
      std::iota(exact.begin(), exact.end(), 0);
      std::stable_sort(
        exact.begin(), exact.end(), [&](int a, int b) { return scores[a] < scores[b]; });
      for (size_t si = 0; si < sizes.size(); ++si)
      {
        std::vector<int> truth;
        needed[si][qi] = NeededShortlist(
          scores,
          exact,
          byEmbedding,
          [&](int e) { return e != q && position[e] < sizes[si]; },
          truth);
      }
      PrintNeeded(qi, nq, q, needed);
    }
    nlohmann::json rows;
    std::cout << "reflection " << (reflect ? "allowed" : "not allowed") << " (" << nq
              << " queries, " << Seconds(start) << " s, exact scores of " << reused
              << " read from -o, " << exactCpu << " CPU-s for the others):\n";
    for (size_t si = 0; si < sizes.size(); ++si)
      rows.push_back(ReportNeeded(sizes[si], needed[si]));
    report[reflect ? "mirrors" : "proper"] = rows;
  }
  report["load_after"] = Load();
  if (!options.Json.empty())
    std::ofstream(options.Json) << report.dump(2) << "\n";
  return 0;
}

int main(int argc, char* argv[])
{
  const Options options = Parse(argc, argv);
  if (options.Mode == "generate" && !options.Output.empty())
    return Generate(options);
  if (options.Mode == "recall" && !options.Indexes.empty())
    return Recall(options);
  if (options.Mode == "ann" && !options.Indexes.empty())
    return Ann(options);
  if (options.Mode == "search" && !options.Indexes.empty())
    return Search(options);
  if (options.Mode == "scale" && !options.Indexes.empty())
    return Scale(options);
  if (options.Mode == "scale-search" && !options.Indexes.empty() && !options.QueryIndex.empty())
    return ScaleSearch(options);
  if (options.Mode == "growth" && !options.Indexes.empty())
    return Growth(options);
  if (options.Mode == "growth-stream" && !options.Indexes.empty())
    return GrowthStreamed(options);
  std::cerr << "usage: BenchmarkEmbedding generate -o DB | recall --index DB | ann --index DB | "
               "search --index DB\n";
  return 2;
}
