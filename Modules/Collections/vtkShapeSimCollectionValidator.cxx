#include "vtkShapeSimCollectionValidator.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMeshReader.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkShapeSimSurfaceValidator.h"

#include "vtkCommand.h"
#include "vtkIdList.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"

#include <chrono>
#include <new>
#include <vector>

vtkStandardNewMacro(vtkShapeSimCollectionValidator);

namespace
{
using Clock = std::chrono::steady_clock;

const vtkShapeSimSurfaceReport& EmptyReport()
{
  static const vtkShapeSimSurfaceReport report;
  return report;
}
}

namespace
{
struct FileResult
{
  int Status = vtkShapeSimCollectionValidator::NotValidated;
  std::string Defect;
  std::string Message;
  std::string Format;
  vtkShapeSimSurfaceReport Report;
  vtkSmartPointer<vtkPolyData> Surface;
  double Megabytes = 0.0;
  double Seconds = 0.0;
};
}

struct vtkShapeSimCollectionValidator::Internals
{
  std::vector<std::string> FileNames;
  std::vector<FileResult> Results;
  // A surface read again by GetSurface(), held for its caller.
  vtkSmartPointer<vtkPolyData> ReadAgain;

  // Reads and validates file i into `result` (surface included when good)
  // with the settings of `settings`.
  void Load(vtkIdType i, vtkShapeSimSurfaceValidator* settings, FileResult& result) const;
};

vtkShapeSimCollectionValidator::vtkShapeSimCollectionValidator()
  : Internal(new Internals)
{
}
vtkShapeSimCollectionValidator::~vtkShapeSimCollectionValidator() = default;

void vtkShapeSimCollectionValidator::SetFileNames(vtkStringArray* files)
{
  this->Internal->FileNames.clear();
  for (vtkIdType i = 0; files && i < files->GetNumberOfValues(); ++i)
  {
    this->Internal->FileNames.push_back(files->GetValue(i));
  }
  this->Internal->Results.assign(this->Internal->FileNames.size(), FileResult());
  this->Internal->ReadAgain = nullptr;
  this->KeptMegabytes = 0.0;
  this->ErrorCode = 0;
  this->ValidateSeconds = 0.0;
  this->Modified();
}

vtkIdType vtkShapeSimCollectionValidator::GetNumberOfFiles() const
{
  return static_cast<vtkIdType>(this->Internal->FileNames.size());
}

const char* vtkShapeSimCollectionValidator::GetFileName(vtkIdType i) const
{
  return i >= 0 && i < this->GetNumberOfFiles()
           ? this->Internal->FileNames[static_cast<size_t>(i)].c_str()
           : nullptr;
}

void vtkShapeSimCollectionValidator::Internals::Load(vtkIdType i,
  vtkShapeSimSurfaceValidator* settings,
  FileResult& result) const
{
  const auto start = Clock::now();
  const std::string& path = this->FileNames[static_cast<size_t>(i)];
  result = FileResult();
  try
  {
    vtkNew<vtkShapeSimSurfaceLoader> loader;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(loader);
    loader->GetValidator()->CopySettings(settings);
    vtkSmartPointer<vtkPolyData> surface = loader->Load(path);
    result.Report = loader->GetReport();
    if (surface)
    {
      result.Status = Good;
      result.Format = loader->GetFormat();
      result.Surface = surface;
      result.Megabytes = static_cast<double>(surface->GetActualMemorySize()) / 1024.0;
    }
    else
    {
      result.Status =
        vtkShapeSimErrorCode::IsInputDefect(loader->GetErrorCode()) ? Bad : InternalFailure;
      result.Defect = errors->GetFirstError();
      result.Message = path + ": " + result.Defect;
    }
  }
  catch (const std::bad_alloc&)
  {
    result = FileResult();
    result.Status = InternalFailure;
    result.Defect = "out of memory";
    result.Message = path + ": out of memory";
  }
  result.Seconds = std::chrono::duration<double>(Clock::now() - start).count();
}

bool vtkShapeSimCollectionValidator::Validate()
{
  const auto start = Clock::now();
  this->Internal->Results.assign(this->Internal->FileNames.size(), FileResult());
  this->Internal->ReadAgain = nullptr;
  this->KeptMegabytes = 0.0;
  this->ErrorCode = 0;
  const vtkIdType n = this->GetNumberOfFiles();
  bool complete = true;
  for (vtkIdType i = 0; i < n; ++i)
  {
    FileResult& result = this->Internal->Results[static_cast<size_t>(i)];
    this->Internal->Load(i, this->Validator, result);
    if (result.Status == Good)
    {
      if (this->KeptMegabytes + result.Megabytes <= this->MaximumKeptMegabytes)
      {
        this->KeptMegabytes += result.Megabytes;
      }
      else
      {
        result.Surface = nullptr; // read again by GetSurface()
      }
    }
    this->CurrentFile = i;
    double fraction = static_cast<double>(i + 1) / static_cast<double>(n);
    this->InvokeEvent(vtkCommand::ProgressEvent, &fraction);
    if (result.Status == InternalFailure || (result.Status == Bad && this->StopAtFirstBad))
    {
      this->ErrorCode = result.Status == Bad
                          ? static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput)
                          : static_cast<unsigned long>(vtkShapeSimErrorCode::InternalFailure);
      vtkErrorMacro(<< result.Message);
      complete = false;
      break;
    }
  }
  this->CurrentFile = -1;
  this->ValidateSeconds = std::chrono::duration<double>(Clock::now() - start).count();
  return complete;
}

int vtkShapeSimCollectionValidator::GetStatus(vtkIdType i) const
{
  if (i < 0 || i >= static_cast<vtkIdType>(this->Internal->Results.size()))
  {
    return NotValidated;
  }
  return this->Internal->Results[static_cast<size_t>(i)].Status;
}

std::string vtkShapeSimCollectionValidator::GetDefect(vtkIdType i) const
{
  return this->GetStatus(i) == NotValidated
           ? std::string()
           : this->Internal->Results[static_cast<size_t>(i)].Defect;
}

std::string vtkShapeSimCollectionValidator::GetFileErrorMessage(vtkIdType i) const
{
  return this->GetStatus(i) == NotValidated
           ? std::string()
           : this->Internal->Results[static_cast<size_t>(i)].Message;
}

const vtkShapeSimSurfaceReport& vtkShapeSimCollectionValidator::GetReport(vtkIdType i) const
{
  return this->GetStatus(i) == NotValidated
           ? EmptyReport()
           : this->Internal->Results[static_cast<size_t>(i)].Report;
}

std::string vtkShapeSimCollectionValidator::GetFormat(vtkIdType i) const
{
  return this->GetStatus(i) == NotValidated
           ? std::string()
           : this->Internal->Results[static_cast<size_t>(i)].Format;
}

double vtkShapeSimCollectionValidator::GetSeconds(vtkIdType i) const
{
  return this->GetStatus(i) == NotValidated
           ? 0.0
           : this->Internal->Results[static_cast<size_t>(i)].Seconds;
}

vtkIdType vtkShapeSimCollectionValidator::GetFirstBad() const
{
  for (size_t i = 0; i < this->Internal->Results.size(); ++i)
  {
    if (this->Internal->Results[i].Status == Bad ||
        this->Internal->Results[i].Status == InternalFailure)
    {
      return static_cast<vtkIdType>(i);
    }
  }
  return -1;
}

void vtkShapeSimCollectionValidator::GetBadFiles(vtkIdList* bad) const
{
  if (!bad)
  {
    return;
  }
  bad->Reset();
  for (size_t i = 0; i < this->Internal->Results.size(); ++i)
  {
    if (this->Internal->Results[i].Status == Bad ||
        this->Internal->Results[i].Status == InternalFailure)
    {
      bad->InsertNextId(static_cast<vtkIdType>(i));
    }
  }
}

vtkIdType vtkShapeSimCollectionValidator::GetNumberOfGoodFiles() const
{
  vtkIdType good = 0;
  for (const FileResult& result : this->Internal->Results)
  {
    good += result.Status == Good;
  }
  return good;
}

vtkPolyData* vtkShapeSimCollectionValidator::GetSurface(vtkIdType i)
{
  if (!this->IsGood(i))
  {
    return nullptr;
  }
  FileResult& result = this->Internal->Results[static_cast<size_t>(i)];
  if (result.Surface)
  {
    return result.Surface;
  }
  FileResult again;
  this->Internal->Load(i, this->Validator, again);
  if (again.Status != Good)
  {
    this->ErrorCode = again.Status == Bad
                        ? static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput)
                        : static_cast<unsigned long>(vtkShapeSimErrorCode::InternalFailure);
    vtkErrorMacro(<< again.Message);
    return nullptr;
  }
  // Not kept: the budget was spent when it was validated.
  this->Internal->ReadAgain = again.Surface;
  return this->Internal->ReadAgain;
}

void vtkShapeSimCollectionValidator::ReleaseSurface(vtkIdType i)
{
  if (this->IsGood(i) && this->Internal->Results[static_cast<size_t>(i)].Surface)
  {
    FileResult& result = this->Internal->Results[static_cast<size_t>(i)];
    result.Surface = nullptr;
    this->KeptMegabytes -= result.Megabytes;
  }
  this->Internal->ReadAgain = nullptr;
}

void vtkShapeSimCollectionValidator::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "StopAtFirstBad: " << this->StopAtFirstBad << "\n";
  os << indent << "MaximumKeptMegabytes: " << this->MaximumKeptMegabytes << "\n";
  os << indent << "NumberOfFiles: " << this->Internal->FileNames.size() << "\n";
  os << indent << "NumberOfGoodFiles: " << this->GetNumberOfGoodFiles() << "\n";
  os << indent << "KeptMegabytes: " << this->KeptMegabytes << "\n";
  os << indent << "ValidateSeconds: " << this->ValidateSeconds << "\n";
  os << indent << "Validator:\n";
  this->Validator->PrintSelf(os, indent.GetNextIndent());
}
