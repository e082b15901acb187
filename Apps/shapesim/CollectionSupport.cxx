#include "CollectionSupport.h"
#include "MpiSupport.h"

#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkShapeSimErrorCode.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <mutex>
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

ProgressBar::~ProgressBar()
{
  if (this->Followed)
  {
    this->Followed->RemoveObserver(this->FollowTag);
  }
}

void ProgressBar::Follow(vtkObject* algorithm)
{
  this->Followed = algorithm;
  this->FollowTag =
    algorithm->AddObserver(vtkCommand::ProgressEvent, this, &ProgressBar::OnProgress);
}

void ProgressBar::OnProgress(vtkObject*, unsigned long, void* data)
{
  const double fraction = *static_cast<double*>(data);
  const size_t count = static_cast<size_t>(fraction * static_cast<double>(this->Total) + 0.5);
  while (this->Count < std::min(count, this->Total))
  {
    this->Step();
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

//------------------------------------------------------------------------------
namespace
{
Described DescribeSurface(const std::string& path,
  vtkPolyData* surface,
  const vtkShapeSimSurfaceReport& report,
  int resolution,
  int bins,
  vtkMultiProcessController* controller = nullptr)
{
  vtkNew<vtkShapeSimShapeDescriptor> descriptor;
  descriptor->SetResolution(resolution);
  descriptor->SetNumberOfBins(bins);
  descriptor->SetController(controller);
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
  LoadedSurface loaded = LoadValidatedSurface(path);
  Described described = DescribeSurface(path, loaded.Surface, loaded.Report, resolution, bins);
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
  Described described = DescribeSurface(path, surface, validator->GetReport(i), resolution, bins);
  Prepare(described);
  return described;
}

Described DescribeMeshOnAllRanks(const std::string& path, int resolution, int bins)
{
  if (mpi::Size() == 1)
  {
    return DescribeMesh(path, resolution, bins);
  }
  // Each rank reads the mesh, then describes its piece of the lattice and
  // all join the pieces (vtkShapeSimShapeDescriptor on the job's controller).
  LoadedSurface loaded;
  mpi::Collectively([&] { loaded = LoadValidatedSurface(path); });
  Described described;
  mpi::Collectively(
    [&]
    {
      described =
        DescribeSurface(path, loaded.Surface, loaded.Report, resolution, bins, mpi::Controller());
      Prepare(described);
    });
  return described;
}

void RunAlgorithm(vtkAlgorithm* algorithm)
{
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(algorithm);
  algorithm->Update();
  if (algorithm->GetErrorCode() == vtkShapeSimErrorCode::BadInput)
  {
    throw InputError(std::string(), errors->GetFirstError());
  }
  if (algorithm->GetErrorCode() != 0 || errors->HasErrors())
  {
    throw InternalError(errors->GetFirstError());
  }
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
