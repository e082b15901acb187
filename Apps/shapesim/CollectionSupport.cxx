#include "CollectionSupport.h"
#include "MpiSupport.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimExactDistance.h"
#include "vtkUnsignedCharArray.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <unistd.h>

namespace shapesim
{
ProgressBar::ProgressBar(const CommonOptions& options, std::string what, size_t total)
  : Enabled(!options.Quiet && total > 0 && mpi::IsRoot())
  , Terminal(isatty(fileno(stderr)) != 0)
  , What(std::move(what))
  , Total(total)
{
}

void ProgressBar::Step(const std::string& item)
{
  ++this->Count;
  if (!this->Enabled)
  {
    return;
  }
  const double fraction = static_cast<double>(this->Count) / static_cast<double>(this->Total);
  const double elapsed = SecondsSince(this->Start);
  const double remaining = this->Count ? elapsed / this->Count * (this->Total - this->Count) : 0.0;
  std::ostringstream line;
  if (this->Terminal)
  {
    const int width = 30, filled = static_cast<int>(fraction * width);
    line << "\r" << this->What << " [" << std::string(filled, '#')
         << std::string(width - filled, '.') << "] " << this->Count << "/" << this->Total
         << std::fixed << std::setprecision(0) << "  " << elapsed << " s, ~" << remaining
         << " s left ";
    std::cerr << line.str() << std::flush;
    return;
  }
  const int tenth = static_cast<int>(fraction * 10.0);
  if (tenth != this->LastTenth)
  {
    this->LastTenth = tenth;
    line << this->What << ": " << this->Count << "/" << this->Total << std::fixed
         << std::setprecision(1) << " (" << elapsed << " s, ~" << remaining << " s left)";
    if (!item.empty())
    {
      line << " " << item;
    }
    std::cerr << line.str() << "\n";
  }
}

void ProgressBar::Done()
{
  if (this->Enabled && this->Terminal)
  {
    std::cerr << "\n";
  }
}

//------------------------------------------------------------------------------
std::vector<std::string> ExpandInputs(const std::vector<std::string>& inputs)
{
  namespace fs = std::filesystem;
  static const char* const extensions[] = { ".stl", ".ply", ".obj", ".off", ".vtp", ".vtk" };
  std::vector<std::string> files;
  for (const std::string& input : inputs)
  {
    std::error_code error;
    if (fs::is_directory(input, error))
    {
      std::vector<std::string> found;
      for (const auto& item : fs::recursive_directory_iterator(input, error))
      {
        std::string extension = item.path().extension().string();
        std::transform(extension.begin(), extension.end(), extension.begin(), ::tolower);
        if (item.is_regular_file() &&
            std::find(std::begin(extensions), std::end(extensions), extension) !=
              std::end(extensions))
        {
          found.push_back(item.path().string());
        }
      }
      if (error)
      {
        throw InputError(input, "cannot list the folder: " + error.message());
      }
      if (found.empty())
      {
        throw InputError(input, "folder has no mesh files (.stl .ply .obj .off .vtp .vtk)");
      }
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    }
    else if (fs::exists(input, error))
    {
      files.push_back(input);
    }
    else
    {
      throw InputError(input, "no such file");
    }
  }
  return files;
}

std::string CanonicalKey(const std::string& path)
{
  std::error_code error;
  const auto canonical = std::filesystem::weakly_canonical(std::filesystem::absolute(path), error);
  return error ? std::filesystem::absolute(path).lexically_normal().string() : canonical.string();
}

//------------------------------------------------------------------------------
namespace
{
Described DescribeSurface(const std::string& path,
  vtkPolyData* surface,
  const vtkShapeSimSurfaceReport& report,
  int resolution,
  int bins,
  int piece,
  int pieces)
{
  vtkNew<vtkShapeSimShapeDescriptor> descriptor;
  descriptor->SetResolution(resolution);
  descriptor->SetNumberOfBins(bins);
  descriptor->SetPiece(piece);
  descriptor->SetNumberOfPieces(pieces);
  descriptor->SetInputData(surface);
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(descriptor);
  descriptor->Update();
  if (descriptor->GetErrorCode() != 0 || errors->HasErrors())
  {
    const std::string message = errors->GetFirstError();
    if (descriptor->GetErrorCode() == vtkShapeSimErrorCode::BadInput)
    {
      throw InputError(path, message);
    }
    throw InternalError(path + ": " + message);
  }
  Described described;
  described.Path = path;
  described.Surface = surface;
  described.Descriptor = descriptor->GetOutput();
  for (const auto& defect : report.Defects)
  {
    described.Notes.push_back(
      defect.Kind + " (" + std::to_string(defect.Count) + "): " + defect.Action);
  }
  return described;
}

Described DescribePiece(const std::string& path, int resolution, int bins, int piece, int pieces)
{
  LoadedSurface loaded = LoadValidatedSurface(path);
  return DescribeSurface(path, loaded.Surface, loaded.Report, resolution, bins, piece, pieces);
}

void Prepare(Described& described)
{
  std::string error;
  described.Shape = vtkShapeSimDescriptorMatcher::Prepare(described.Descriptor, &error);
  if (!described.Shape)
  {
    throw InternalError(described.Path + ": " + error);
  }
}
}

Described DescribeMesh(const std::string& path, int resolution, int bins)
{
  Described described = DescribePiece(path, resolution, bins, 0, 1);
  Prepare(described);
  return described;
}

bool ValidatedFiles::IsSkipped(size_t position) const
{
  return std::any_of(this->Skipped.begin(),
    this->Skipped.end(),
    [position](const SkippedFile& skipped) { return skipped.Position == position; });
}

nlohmann::json ValidatedFiles::SkippedJson() const
{
  nlohmann::json list = nlohmann::json::array();
  for (const SkippedFile& skipped : this->Skipped)
  {
    list.push_back({ { "file", skipped.File }, { "error", skipped.Error } });
  }
  return list;
}

ValidatedFiles ValidateFiles(const CommonOptions& options,
  const std::vector<std::string>& files,
  const std::vector<size_t>& mine,
  bool skipBad)
{
  ValidatedFiles validated;
  validated.Validator = vtkSmartPointer<vtkShapeSimCollectionValidator>::New();
  vtkShapeSimCollectionValidator* validator = validated.Validator;
  ConfigureValidator(validator->GetValidator());
  validator->SetStopAtFirstBad(!skipBad);
  std::vector<std::string> names;
  for (size_t position : mine)
  {
    validated.Local[position] = static_cast<vtkIdType>(names.size());
    names.push_back(files[position]);
  }
  validator->SetFileNames(names);
  ProgressBar progress(options, "validating", names.size());
  validator->SetProgressCallback(
    [&](vtkIdType i, vtkIdType) { progress.Step(names[static_cast<size_t>(i)]); });
  long long at = 0;
  mpi::Collectively(
    [&]
    {
      const bool complete = validator->Validate();
      progress.Done();
      if (!complete)
      {
        // The first bad file in input order wins across ranks.
        const vtkIdType bad = validator->GetFirstBad();
        at = static_cast<long long>(mine[static_cast<size_t>(bad)]);
        if (validator->GetStatus(bad) == vtkShapeSimCollectionValidator::InternalFailure)
        {
          throw InternalError(validator->GetFileErrorMessage(bad));
        }
        throw InputError(names[static_cast<size_t>(bad)], validator->GetDefect(bad));
      }
    },
    &at);
  validated.Seconds = validator->GetValidateSeconds();

  // Every rank's bad files, on every rank, in input order.
  nlohmann::json bad = nlohmann::json::array();
  for (vtkIdType i : validator->GetBadFiles())
  {
    bad.push_back({ mine[static_cast<size_t>(i)],
      names[static_cast<size_t>(i)],
      validator->GetFileErrorMessage(i) });
  }
  for (const std::string& part : mpi::AllGather(bad.dump()))
  {
    for (const auto& item : nlohmann::json::parse(part))
    {
      validated.Skipped.push_back(
        { item[0].get<size_t>(), item[1].get<std::string>(), item[2].get<std::string>() });
    }
  }
  std::sort(validated.Skipped.begin(),
    validated.Skipped.end(),
    [](const auto& a, const auto& b) { return a.Position < b.Position; });
  for (const auto& skipped : validated.Skipped)
  {
    Log(options, "skipped: " + skipped.Error);
  }
  if (names.empty())
  {
    return validated;
  }
  Log(options,
    "validated " + std::to_string(names.size()) + " files in " + std::to_string(validated.Seconds) +
      " s (" + std::to_string(validated.Skipped.size()) + " skipped)");
  return validated;
}

Described DescribeValidated(ValidatedFiles& validated, size_t position, int resolution, int bins)
{
  vtkShapeSimCollectionValidator* validator = validated.Validator;
  const auto found = validated.Local.find(position);
  if (found == validated.Local.end() || !validator->IsGood(found->second))
  {
    throw InternalError("file " + std::to_string(position) + " was not validated by this rank");
  }
  const vtkIdType i = found->second;
  const std::string path = validator->GetFileNames()[static_cast<size_t>(i)];
  vtkSmartPointer<vtkPolyData> surface = validator->GetSurface(i);
  if (!surface)
  {
    // Read again (not kept in memory) and no longer valid: changed since.
    if (validator->GetErrorCode() == vtkShapeSimErrorCode::InternalFailure)
    {
      throw InternalError(validator->GetErrorMessage());
    }
    throw InputError(std::string(), validator->GetErrorMessage());
  }
  validator->ReleaseSurface(i);
  Described described =
    DescribeSurface(path, surface, validator->GetReport(i), resolution, bins, 0, 1);
  Prepare(described);
  return described;
}

Described DescribeMeshOnAllRanks(const std::string& path, int resolution, int bins)
{
  if (mpi::Size() == 1)
  {
    return DescribeMesh(path, resolution, bins);
  }
  Described described;
  std::string mine;
  mpi::Collectively(
    [&]
    {
      described = DescribePiece(path, resolution, bins, mpi::Rank(), mpi::Size());
      auto* codes = vtkUnsignedCharArray::SafeDownCast(
        described.Descriptor->GetPointData()->GetArray("ExteriorBin"));
      if (!codes)
      {
        throw InternalError(path + ": the descriptor has no ExteriorBin codes");
      }
      int dims[3];
      described.Descriptor->GetDimensions(dims);
      int first, end;
      vtkShapeSimExactDistance::PieceLayers(dims[2], mpi::Rank(), mpi::Size(), first, end);
      const size_t layer = static_cast<size_t>(dims[0]) * dims[1];
      mine.assign(
        reinterpret_cast<const char*>(codes->GetPointer(0)) + layer * first, layer * (end - first));
    });
  // Layers are the slowest index: the pieces in rank order are the whole box.
  const std::vector<std::string> pieces = mpi::AllGather(mine);
  mpi::Collectively(
    [&]
    {
      auto* codes = vtkUnsignedCharArray::SafeDownCast(
        described.Descriptor->GetPointData()->GetArray("ExteriorBin"));
      size_t offset = 0;
      const size_t total = static_cast<size_t>(codes->GetNumberOfValues());
      for (const std::string& piece : pieces)
      {
        if (offset + piece.size() > total)
        {
          throw InternalError(path + ": the ranks' descriptor pieces do not fit one box");
        }
        std::copy(piece.begin(), piece.end(), codes->GetPointer(0) + offset);
        offset += piece.size();
      }
      if (offset != total)
      {
        throw InternalError(path + ": the ranks' descriptor pieces do not fill the box");
      }
      const unsigned char* c = codes->GetPointer(0);
      const auto occupied = std::count(c, c + total, vtkShapeSimShapeDescriptor::InsideCode);
      if (occupied == 0)
      {
        throw InputError(path,
          "the shape occupies no voxel of the lattice at resolution " + std::to_string(resolution));
      }
      described.Descriptor->GetFieldData()
        ->GetArray("OccupiedVoxels")
        ->SetComponent(0, 0, static_cast<double>(occupied));
      codes->Modified();
      Prepare(described);
    });
  return described;
}

//------------------------------------------------------------------------------
std::vector<vtkShapeSimDescriptorMatcher::Result> ScoreAll(
  const vtkShapeSimDescriptorMatcher* matcher,
  const std::vector<std::shared_ptr<const vtkShapeSimDescriptorMatcher::Shape>>& rows,
  const std::vector<std::shared_ptr<const vtkShapeSimDescriptorMatcher::Shape>>& columns,
  ProgressBar* progress)
{
  const size_t n = rows.size(), m = columns.size();
  std::vector<vtkShapeSimDescriptorMatcher::Result> results(n * m);
  // Row by row so the progress bar moves; the pairs of a row in parallel.
  for (size_t i = 0; i < n; ++i)
  {
    vtkSMPTools::For(0,
      static_cast<vtkIdType>(m),
      [&](vtkIdType begin, vtkIdType end)
      {
        for (vtkIdType j = begin; j < end; ++j)
        {
          results[i * m + j] = matcher->Compare(*rows[i], *columns[j]);
        }
      });
    if (progress)
    {
      progress->Step();
    }
  }
  return results;
}

//------------------------------------------------------------------------------
std::string ShardPath(const std::string& index, int shard, int count)
{
  const std::filesystem::path path(index);
  const std::string name = path.stem().string() + "-" + std::to_string(shard + 1) + "-of-" +
                           std::to_string(count) + path.extension().string();
  return (path.parent_path() / name).string();
}

int ShardOfKey(const std::string& key, int count)
{
  // FNV-1a, 64 bits: the same on every machine and every run (std::hash is not
  // guaranteed to be).
  std::uint64_t hash = 14695981039346656037ull;
  for (unsigned char c : key)
  {
    hash = (hash ^ c) * 1099511628211ull;
  }
  return static_cast<int>(hash % static_cast<std::uint64_t>(std::max(1, count)));
}

int FindShardCount(const std::string& index)
{
  namespace fs = std::filesystem;
  const fs::path path(index);
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const std::string prefix = path.stem().string() + "-", suffix = path.extension().string();
  std::set<int> counts;
  std::error_code error;
  for (const auto& item : fs::directory_iterator(folder, error))
  {
    const std::string name = item.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() ||
        name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    {
      continue;
    }
    // The middle must be "<i>-of-<S>".
    const std::string middle =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    int shard = 0, count = 0;
    char tail = 0;
    if (std::sscanf(middle.c_str(), "%d-of-%d%c", &shard, &count, &tail) == 2 && shard >= 1 &&
        count >= 1 && shard <= count &&
        middle == std::to_string(shard) + "-of-" + std::to_string(count))
    {
      counts.insert(count);
    }
  }
  if (counts.empty())
  {
    return 0;
  }
  if (counts.size() > 1)
  {
    throw InputError(index,
      "shard files of " + std::to_string(counts.size()) + " different shard counts exist (" +
        ShardPath(index, 0, *counts.begin()) + ", " + ShardPath(index, 0, *counts.rbegin()) +
        "); remove the stale set");
  }
  const int count = *counts.begin();
  for (int s = 0; s < count; ++s)
  {
    if (!fs::exists(ShardPath(index, s, count)))
    {
      throw InputError(ShardPath(index, s, count),
        "missing: the index " + index + " has " + std::to_string(count) + " shards");
    }
  }
  return count;
}

std::vector<std::string> ExpandIndexFiles(const std::vector<std::string>& given)
{
  std::vector<std::string> files;
  for (const std::string& index : given)
  {
    std::error_code error;
    if (std::filesystem::exists(index, error))
    {
      files.push_back(index);
      continue;
    }
    const int count = FindShardCount(index);
    if (count == 0)
    {
      files.push_back(index); // opening it says what is wrong
      continue;
    }
    for (int s = 0; s < count; ++s)
    {
      files.push_back(ShardPath(index, s, count));
    }
  }
  return files;
}

nlohmann::json MatrixJson(const double m[16])
{
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
  {
    rows.push_back({ m[4 * r], m[4 * r + 1], m[4 * r + 2], m[4 * r + 3] });
  }
  return rows;
}
}
