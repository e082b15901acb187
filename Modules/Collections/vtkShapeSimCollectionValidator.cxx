#include "vtkShapeSimCollectionValidator.h"

#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimMeshReader.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkShapeSimSurfaceValidator.h"

#include "vtkObjectFactory.h"
#include "vtkPolyData.h"

#include <chrono>
#include <new>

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

vtkShapeSimCollectionValidator::vtkShapeSimCollectionValidator() = default;
vtkShapeSimCollectionValidator::~vtkShapeSimCollectionValidator() = default;

void vtkShapeSimCollectionValidator::SetFileNames(const std::vector<std::string>& files)
{
  this->FileNames = files;
  this->Results.assign(files.size(), FileResult());
  this->KeptMegabytes = 0.0;
  this->ErrorCode = 0;
  this->ErrorMessage.clear();
  this->ValidateSeconds = 0.0;
  this->Modified();
}

void vtkShapeSimCollectionValidator::Load(vtkIdType i, FileResult& result) const
{
  const auto start = Clock::now();
  const std::string& path = this->FileNames[static_cast<size_t>(i)];
  result = FileResult();
  try
  {
    vtkNew<vtkShapeSimSurfaceLoader> loader;
    vtkNew<vtkShapeSimErrorObserver> errors;
    errors->ObserveErrorsOf(loader);
    loader->GetValidator()->CopySettings(this->Validator);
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
  this->Results.assign(this->FileNames.size(), FileResult());
  this->KeptMegabytes = 0.0;
  this->ErrorCode = 0;
  this->ErrorMessage.clear();
  const vtkIdType n = this->GetNumberOfFiles();
  bool complete = true;
  for (vtkIdType i = 0; i < n; ++i)
  {
    FileResult& result = this->Results[static_cast<size_t>(i)];
    this->Load(i, result);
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
    if (this->ProgressCallback)
    {
      this->ProgressCallback(i, n);
    }
    if (result.Status == InternalFailure || (result.Status == Bad && this->StopAtFirstBad))
    {
      this->ErrorCode = result.Status == Bad
                          ? static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput)
                          : static_cast<unsigned long>(vtkShapeSimErrorCode::InternalFailure);
      this->ErrorMessage = result.Message;
      complete = false;
      break;
    }
  }
  this->ValidateSeconds = std::chrono::duration<double>(Clock::now() - start).count();
  return complete;
}

int vtkShapeSimCollectionValidator::GetStatus(vtkIdType i) const
{
  if (i < 0 || i >= static_cast<vtkIdType>(this->Results.size()))
  {
    return NotValidated;
  }
  return this->Results[static_cast<size_t>(i)].Status;
}

std::string vtkShapeSimCollectionValidator::GetDefect(vtkIdType i) const
{
  return this->GetStatus(i) == NotValidated ? std::string()
                                            : this->Results[static_cast<size_t>(i)].Defect;
}

std::string vtkShapeSimCollectionValidator::GetFileErrorMessage(vtkIdType i) const
{
  return this->GetStatus(i) == NotValidated ? std::string()
                                            : this->Results[static_cast<size_t>(i)].Message;
}

const vtkShapeSimSurfaceReport& vtkShapeSimCollectionValidator::GetReport(vtkIdType i) const
{
  return this->GetStatus(i) == NotValidated ? EmptyReport()
                                            : this->Results[static_cast<size_t>(i)].Report;
}

std::string vtkShapeSimCollectionValidator::GetFormat(vtkIdType i) const
{
  return this->GetStatus(i) == NotValidated ? std::string()
                                            : this->Results[static_cast<size_t>(i)].Format;
}

double vtkShapeSimCollectionValidator::GetSeconds(vtkIdType i) const
{
  return this->GetStatus(i) == NotValidated ? 0.0 : this->Results[static_cast<size_t>(i)].Seconds;
}

vtkIdType vtkShapeSimCollectionValidator::GetFirstBad() const
{
  for (size_t i = 0; i < this->Results.size(); ++i)
  {
    if (this->Results[i].Status == Bad || this->Results[i].Status == InternalFailure)
    {
      return static_cast<vtkIdType>(i);
    }
  }
  return -1;
}

std::vector<vtkIdType> vtkShapeSimCollectionValidator::GetBadFiles() const
{
  std::vector<vtkIdType> bad;
  for (size_t i = 0; i < this->Results.size(); ++i)
  {
    if (this->Results[i].Status == Bad || this->Results[i].Status == InternalFailure)
    {
      bad.push_back(static_cast<vtkIdType>(i));
    }
  }
  return bad;
}

vtkIdType vtkShapeSimCollectionValidator::GetNumberOfGoodFiles() const
{
  vtkIdType good = 0;
  for (const FileResult& result : this->Results)
  {
    good += result.Status == Good;
  }
  return good;
}

vtkSmartPointer<vtkPolyData> vtkShapeSimCollectionValidator::GetSurface(vtkIdType i)
{
  if (!this->IsGood(i))
  {
    return nullptr;
  }
  FileResult& result = this->Results[static_cast<size_t>(i)];
  if (result.Surface)
  {
    return result.Surface;
  }
  FileResult again;
  this->Load(i, again);
  if (again.Status != Good)
  {
    this->ErrorCode = again.Status == Bad
                        ? static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput)
                        : static_cast<unsigned long>(vtkShapeSimErrorCode::InternalFailure);
    this->ErrorMessage = again.Message;
    return nullptr;
  }
  return again.Surface; // not kept: the budget was spent when it was validated
}

void vtkShapeSimCollectionValidator::ReleaseSurface(vtkIdType i)
{
  if (this->IsGood(i) && this->Results[static_cast<size_t>(i)].Surface)
  {
    FileResult& result = this->Results[static_cast<size_t>(i)];
    result.Surface = nullptr;
    this->KeptMegabytes -= result.Megabytes;
  }
}

void vtkShapeSimCollectionValidator::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "StopAtFirstBad: " << this->StopAtFirstBad << "\n";
  os << indent << "MaximumKeptMegabytes: " << this->MaximumKeptMegabytes << "\n";
  os << indent << "NumberOfFiles: " << this->FileNames.size() << "\n";
  os << indent << "NumberOfGoodFiles: " << this->GetNumberOfGoodFiles() << "\n";
  os << indent << "KeptMegabytes: " << this->KeptMegabytes << "\n";
  os << indent << "ValidateSeconds: " << this->ValidateSeconds << "\n";
  os << indent << "ErrorMessage: " << this->ErrorMessage << "\n";
  os << indent << "Validator:\n";
  this->Validator->PrintSelf(os, indent.GetNextIndent());
}
