#include "CollectionSupport.h"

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
  : Enabled(!options.Quiet && total > 0)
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
Described DescribeMesh(const std::string& path, int resolution, int bins)
{
  LoadedSurface loaded = LoadValidatedSurface(path);
  vtkNew<vtkShapeSimShapeDescriptor> descriptor;
  descriptor->SetResolution(resolution);
  descriptor->SetNumberOfBins(bins);
  descriptor->SetInputData(loaded.Surface);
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
  described.Surface = loaded.Surface;
  described.Descriptor = descriptor->GetOutput();
  std::string error;
  described.Shape = vtkShapeSimDescriptorMatcher::Prepare(described.Descriptor, &error);
  if (!described.Shape)
  {
    throw InternalError(path + ": " + error);
  }
  for (const auto& defect : loaded.Report.Defects)
  {
    described.Notes.push_back(
      defect.Kind + " (" + std::to_string(defect.Count) + "): " + defect.Action);
  }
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
