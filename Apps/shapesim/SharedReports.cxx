#include "SharedReports.h"
#include "LoadValidatedSurface.h"

#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkMatrix4x4.h"
#include "vtkPointData.h"
#include "vtkShapeSimCanonicalPose.h"
#include "vtkShapeSimSignedDistanceField.h"
#include "vtkStringArray.h"

#include <sstream>
#include <utility>

namespace shapesim
{
std::vector<std::string> Lines(const std::string& text)
{
  std::vector<std::string> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);)
  {
    lines.push_back(line);
  }
  return lines;
}

nlohmann::json StringsJson(vtkStringArray* values)
{
  nlohmann::json list = nlohmann::json::array();
  for (vtkIdType i = 0; values && i < values->GetNumberOfValues(); ++i)
  {
    list.push_back(values->GetValue(i));
  }
  return list;
}

void LogValues(const CommonOptions& options, const std::string& prefix, vtkStringArray* values)
{
  for (vtkIdType i = 0; values && i < values->GetNumberOfValues(); ++i)
  {
    Log(options, prefix + values->GetValue(i));
  }
}

void LogDefects(const CommonOptions& options, const LoadedSurface& loaded)
{
  for (const auto& d : loaded.Report.Defects)
  {
    Log(options, loaded.File + ": " + d.Kind + " x" + std::to_string(d.Count) + ": " + d.Action);
  }
}

nlohmann::json RowMajorJson(vtkMatrix4x4* matrix)
{
  nlohmann::json values = nlohmann::json::array();
  for (int i = 0; i < 4; ++i)
  {
    for (int j = 0; j < 4; ++j)
    {
      values.push_back(matrix->GetElement(i, j));
    }
  }
  return values;
}

//------------------------------------------------------------------------------
nlohmann::json DistanceFieldJson(vtkShapeSimSignedDistanceField* field,
  vtkShapeSimCanonicalPose* pose,
  const std::string& mesh,
  const std::string& output,
  const nlohmann::json& timings)
{
  const bool zbuffer = field->GetBackend() == vtkShapeSimSignedDistanceField::ZBuffer;
  vtkImageData* image = field->GetOutput();
  const int* dims = image->GetDimensions();
  const double* spacing = image->GetSpacing();
  const double* origin = image->GetOrigin();
  double range[2];
  image->GetPointData()->GetArray("SignedDistance")->GetRange(range);
  nlohmann::json json;
  json["array"] = "SignedDistance";
  json["dims"] = { dims[0], dims[1], dims[2] };
  json["spacing"] = { spacing[0], spacing[1], spacing[2] };
  json["origin"] = { origin[0], origin[1], origin[2] };
  json["gl"] = zbuffer ? nlohmann::json(field->GetRenderBackendUsed()) : nlohmann::json(nullptr);
  if (zbuffer)
  {
    json["renders"] = field->GetNumberOfRenders();
    json["slices_per_render"] = field->GetSlicesPerRenderUsed();
  }
  json["range"] = { range[0], range[1] };
  json["file"] = mesh;
  json["output"] = output;
  json["resolution"] = field->GetResolution();
  json["backend"] = vtkShapeSimSignedDistanceField::GetBackendName(field->GetBackend());
  json["canonical"] = pose ? nlohmann::json{ { "matrix", RowMajorJson(pose->GetMatrix()) },
    { "scale", pose->GetScale() } }
                           : nlohmann::json(nullptr);
  json["timings"] = timings;
  return json;
}

std::string DistanceFieldSummary(vtkShapeSimSignedDistanceField* field, const std::string& output)
{
  const int* dims = field->GetOutput()->GetDimensions();
  return "sdf: " + output + ": " + std::to_string(dims[0]) + " x " + std::to_string(dims[1]) +
         " x " + std::to_string(dims[2]) + " points, " +
         vtkShapeSimSignedDistanceField::GetBackendName(field->GetBackend()) + " backend, " +
         std::to_string(field->GetComputeSeconds()) + " s";
}

//------------------------------------------------------------------------------
TenthsLog::TenthsLog(const CommonOptions& options,
  vtkObject* algorithm,
  std::string prefix,
  bool enabled)
  : Options(options)
  , Algorithm(algorithm)
  , Prefix(std::move(prefix))
{
  if (enabled)
  {
    this->Tag = algorithm->AddObserver(vtkCommand::ProgressEvent, this, &TenthsLog::OnProgress);
  }
}

TenthsLog::~TenthsLog()
{
  if (this->Tag != 0)
  {
    this->Algorithm->RemoveObserver(this->Tag);
  }
}

void TenthsLog::OnProgress(vtkObject*, unsigned long, void* data)
{
  const double fraction = *static_cast<double*>(data);
  while (this->NextTenth <= 10 && fraction >= this->NextTenth / 10.0 - 1e-9)
  {
    Log(this->Options, this->Prefix + std::to_string(10 * this->NextTenth) + "%");
    ++this->NextTenth;
  }
}
}
