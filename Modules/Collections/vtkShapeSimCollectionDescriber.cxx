#include "vtkShapeSimCollectionDescriber.h"

#include "vtkCallbackCommand.h"
#include "vtkCharArray.h"
#include "vtkCommunicator.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkMultiProcessController.h"
#include "vtkMultiProcessStream.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkShapeSimCollectionValidator.h"
#include "vtkShapeSimDescriptorMatcher.h"
#include "vtkShapeSimDescriptorMatching.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimShapeDescriptor.h"
#include "vtkShapeSimSurfaceValidator.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTable.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLImageDataWriter.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkShapeSimCollectionDescriber);
vtkCxxSetObjectMacro(vtkShapeSimCollectionDescriber, FileNames, vtkStringArray);
vtkCxxSetObjectMacro(vtkShapeSimCollectionDescriber, Owners, vtkIntArray);
vtkCxxSetObjectMacro(vtkShapeSimCollectionDescriber, Controller, vtkMultiProcessController);

namespace
{
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start)
{
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// What the status table says of one file.
struct FileRow
{
  int Owner = -1;
  int Status = vtkShapeSimCollectionDescriber::NotProcessed;
  std::string Error;
  unsigned long Code = 0;
  std::string Format;
  int Defects = 0;
  std::string Notes;
  double ValidateSeconds = 0.0;
  double DescribeSeconds = 0.0;
};

bool IsFailure(int status)
{
  return status == vtkShapeSimCollectionDescriber::Invalid ||
         status == vtkShapeSimCollectionDescriber::Undescribable ||
         status == vtkShapeSimCollectionDescriber::InternalFailure;
}

// The descriptor as XML bytes (binary, LZ4: every value as it is).
void ImageToBytes(vtkImageData* image, vtkCharArray* bytes)
{
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetWriteToOutputString(true);
  writer->SetDataModeToBinary();
  writer->SetCompressorTypeToLZ4();
  writer->SetHeaderTypeToUInt64();
  const std::string text = writer->Write() ? writer->GetOutputString() : std::string();
  bytes->SetNumberOfValues(static_cast<vtkIdType>(text.size()));
  std::copy(text.begin(), text.end(), bytes->GetPointer(0));
}

vtkSmartPointer<vtkImageData> BytesToImage(vtkCharArray* bytes)
{
  if (bytes->GetNumberOfValues() == 0)
  {
    return nullptr;
  }
  vtkNew<vtkXMLImageDataReader> reader;
  reader->SetReadFromInputString(true);
  reader->SetInputString(
    std::string(bytes->GetPointer(0), static_cast<size_t>(bytes->GetNumberOfValues())));
  reader->Update();
  vtkImageData* output = reader->GetOutput();
  if (reader->GetErrorCode() != 0 || !output || output->GetNumberOfPoints() == 0)
  {
    return nullptr;
  }
  return output;
}
}

struct vtkShapeSimCollectionDescriber::Internals
{
  vtkNew<vtkShapeSimSurfaceValidator> Settings;
  std::vector<FileRow> Rows;
  std::vector<vtkSmartPointer<vtkImageData>> Descriptors;
  std::vector<vtkSmartPointer<vtkPolyData>> Surfaces;
  std::vector<vtkIdType> Mine; // input positions this process reads, ascending
  double ValidateSeconds = 0.0;
  double DescribeSeconds = 0.0;

  // Every process's rows of the files it read, merged on every process: a
  // failure outranks a success, a lower process a higher one.
  void ShareRows(vtkMultiProcessController* controller)
  {
    if (!controller || controller->GetNumberOfProcesses() < 2)
    {
      return;
    }
    vtkMultiProcessStream stream;
    stream << static_cast<int>(this->Mine.size());
    for (vtkIdType i : this->Mine)
    {
      const FileRow& row = this->Rows[static_cast<size_t>(i)];
      stream << static_cast<vtkTypeInt64>(i) << row.Owner << row.Status << row.Error
             << static_cast<vtkTypeUInt64>(row.Code) << row.Format << row.Defects << row.Notes
             << row.ValidateSeconds << row.DescribeSeconds;
    }
    std::vector<vtkMultiProcessStream> parts;
    controller->AllGather(stream, parts);
    std::vector<FileRow> merged(this->Rows.size());
    for (auto& part : parts)
    {
      int count = 0;
      part >> count;
      for (int k = 0; k < count; ++k)
      {
        vtkTypeInt64 i = 0;
        vtkTypeUInt64 code = 0;
        FileRow row;
        part >> i >> row.Owner >> row.Status >> row.Error >> code >> row.Format >> row.Defects >>
          row.Notes >> row.ValidateSeconds >> row.DescribeSeconds;
        row.Code = static_cast<unsigned long>(code);
        FileRow& kept = merged[static_cast<size_t>(i)];
        if (kept.Status == NotProcessed || (IsFailure(row.Status) && !IsFailure(kept.Status)))
        {
          kept = row;
        }
      }
    }
    this->Rows.swap(merged);
  }

  // The failure that stops the run: the first in input order of a kind that
  // stops it (any with SkipBad off, an internal one always); -1 when none.
  vtkIdType FindStop(bool skipBad) const
  {
    for (size_t i = 0; i < this->Rows.size(); ++i)
    {
      const int status = this->Rows[i].Status;
      if (status == InternalFailure || (!skipBad && IsFailure(status)))
      {
        return static_cast<vtkIdType>(i);
      }
    }
    return -1;
  }
};

vtkShapeSimCollectionDescriber::vtkShapeSimCollectionDescriber()
  : Internal(new Internals)
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(3);
}

vtkShapeSimCollectionDescriber::~vtkShapeSimCollectionDescriber()
{
  this->SetFileNames(nullptr);
  this->SetOwners(nullptr);
  this->SetController(nullptr);
}

vtkShapeSimSurfaceValidator* vtkShapeSimCollectionDescriber::GetValidator()
{
  return this->Internal->Settings;
}

vtkMTimeType vtkShapeSimCollectionDescriber::GetMTime()
{
  vtkMTimeType time = std::max(this->Superclass::GetMTime(), this->Internal->Settings->GetMTime());
  if (this->FileNames)
  {
    time = std::max(time, this->FileNames->GetMTime());
  }
  if (this->Owners)
  {
    time = std::max(time, this->Owners->GetMTime());
  }
  return time;
}

int vtkShapeSimCollectionDescriber::FillOutputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), port == 1 ? "vtkTable" : "vtkMultiBlockDataSet");
  return 1;
}

vtkTable* vtkShapeSimCollectionDescriber::GetStatusTable()
{
  return vtkTable::SafeDownCast(this->GetOutputDataObject(1));
}

vtkMultiBlockDataSet* vtkShapeSimCollectionDescriber::GetSurfaces()
{
  return vtkMultiBlockDataSet::SafeDownCast(this->GetOutputDataObject(2));
}

void vtkShapeSimCollectionDescriber::GetDescribed(vtkMultiBlockDataSet* descriptors,
  vtkIdList* positions)
{
  if (descriptors)
  {
    descriptors->SetNumberOfBlocks(0);
  }
  if (positions)
  {
    positions->Reset();
  }
  vtkTable* table = this->GetStatusTable();
  vtkDataArray* status =
    table ? vtkDataArray::SafeDownCast(table->GetColumnByName("status")) : nullptr;
  for (vtkIdType i = 0; status && i < status->GetNumberOfTuples(); ++i)
  {
    if (static_cast<int>(status->GetTuple1(i)) != Described)
    {
      continue;
    }
    if (descriptors)
    {
      descriptors->SetBlock(
        descriptors->GetNumberOfBlocks(), this->GetOutput()->GetBlock(static_cast<unsigned>(i)));
    }
    if (positions)
    {
      positions->InsertNextId(i);
    }
  }
}

void vtkShapeSimCollectionDescriber::DealByCost(vtkDoubleArray* costs,
  int processes,
  vtkIntArray* owners)
{
  if (!costs || !owners)
  {
    return;
  }
  const vtkIdType n = costs->GetNumberOfTuples();
  std::vector<vtkIdType> order(static_cast<size_t>(n));
  for (vtkIdType i = 0; i < n; ++i)
  {
    order[static_cast<size_t>(i)] = i;
  }
  std::stable_sort(order.begin(),
    order.end(),
    [costs](vtkIdType a, vtkIdType b) { return costs->GetValue(a) > costs->GetValue(b); });
  std::vector<double> load(static_cast<size_t>(std::max(1, processes)), 0.0);
  owners->SetNumberOfValues(n);
  for (vtkIdType i : order)
  {
    const auto least = std::min_element(load.begin(), load.end()) - load.begin();
    owners->SetValue(i, static_cast<int>(least));
    load[static_cast<size_t>(least)] += costs->GetValue(i);
  }
}

namespace
{
void WriteTable(vtkTable* table,
  vtkStringArray* files,
  const std::vector<FileRow>& rows,
  vtkIdType firstFailure,
  double validateSeconds,
  double describeSeconds)
{
  table->Initialize();
  vtkNew<vtkStringArray> path, error, format, notes;
  vtkNew<vtkIntArray> owner, status, ok, code, defects;
  vtkNew<vtkDoubleArray> validating, describing;
  path->SetName("path");
  owner->SetName("owner");
  status->SetName("status");
  ok->SetName("ok");
  error->SetName("error");
  code->SetName("error_code");
  format->SetName("format");
  defects->SetName("defects");
  notes->SetName("notes");
  validating->SetName("validate_seconds");
  describing->SetName("describe_seconds");
  for (size_t i = 0; i < rows.size(); ++i)
  {
    const FileRow& row = rows[i];
    path->InsertNextValue(files->GetValue(static_cast<vtkIdType>(i)));
    owner->InsertNextValue(row.Owner);
    status->InsertNextValue(row.Status);
    ok->InsertNextValue(row.Status == vtkShapeSimCollectionDescriber::Described ? 1 : 0);
    error->InsertNextValue(row.Error);
    code->InsertNextValue(static_cast<int>(row.Code));
    format->InsertNextValue(row.Format);
    defects->InsertNextValue(row.Defects);
    notes->InsertNextValue(row.Notes);
    validating->InsertNextValue(row.ValidateSeconds);
    describing->InsertNextValue(row.DescribeSeconds);
  }
  for (vtkAbstractArray* column : std::initializer_list<vtkAbstractArray*>{
         path, owner, status, ok, error, code, format, defects, notes, validating, describing })
  {
    table->AddColumn(column);
  }
  vtkNew<vtkIdTypeArray> first;
  first->SetName("FirstFailure");
  first->InsertNextValue(firstFailure);
  table->GetFieldData()->AddArray(first);
  for (const auto& item : { std::make_pair("ValidateSeconds", validateSeconds),
         std::make_pair("DescribeSeconds", describeSeconds) })
  {
    vtkNew<vtkDoubleArray> seconds;
    seconds->SetName(item.first);
    seconds->InsertNextValue(item.second);
    table->GetFieldData()->AddArray(seconds);
  }
}
}

int vtkShapeSimCollectionDescriber::RequestData(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  this->SetErrorCode(0);
  vtkMultiBlockDataSet* output = vtkMultiBlockDataSet::GetData(outputVector, 0);
  vtkTable* table = vtkTable::GetData(outputVector, 1);
  vtkMultiBlockDataSet* surfacesOut = vtkMultiBlockDataSet::GetData(outputVector, 2);
  output->Initialize();
  table->Initialize();
  surfacesOut->Initialize();
  Internals& in = *this->Internal;
  const vtkIdType n = this->FileNames ? this->FileNames->GetNumberOfValues() : 0;
  vtkMultiProcessController* controller =
    this->Controller && this->Controller->GetNumberOfProcesses() > 1 ? this->Controller : nullptr;
  const int rank = controller ? controller->GetLocalProcessId() : 0;
  const int size = controller ? controller->GetNumberOfProcesses() : 1;
  if (this->Owners && this->Owners->GetNumberOfValues() != n)
  {
    vtkErrorMacro(<< "Owners has " << this->Owners->GetNumberOfValues() << " values for " << n
                  << " files");
    this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
    return 0;
  }
  in.Rows.assign(static_cast<size_t>(n), FileRow());
  in.Descriptors.assign(static_cast<size_t>(n), nullptr);
  in.Surfaces.assign(static_cast<size_t>(n), nullptr);
  in.Mine.clear();
  in.ValidateSeconds = in.DescribeSeconds = 0.0;

  // Who reads what.
  vtkNew<vtkIntArray> owners;
  if (this->ShareEachFile)
  {
    owners->SetNumberOfValues(n);
    owners->FillValue(rank);
  }
  else if (this->Owners)
  {
    owners->DeepCopy(this->Owners);
  }
  else
  {
    // Cost: file size plus 300 KB for the lattice work every shape has
    // (measured on LHDL_CT bones at resolution 32: 0.9 s for a 140 KB
    // patella, 4.2 s for a 1.3 MB femur).
    vtkNew<vtkDoubleArray> costs;
    costs->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      std::error_code error;
      const auto bytes = std::filesystem::file_size(
        static_cast<const std::string&>(this->FileNames->GetValue(i)), error);
      costs->SetValue(i, (error ? 0.0 : static_cast<double>(bytes)) + 300e3);
    }
    DealByCost(costs, size, owners);
  }
  for (vtkIdType i = 0; i < n; ++i)
  {
    if (owners->GetValue(i) == rank)
    {
      in.Mine.push_back(i);
      in.Rows[static_cast<size_t>(i)].Owner = this->ShareEachFile ? 0 : rank;
    }
  }
  const vtkIdType mine = static_cast<vtkIdType>(in.Mine.size());

  // Every file of this process read and validated before any is described.
  const auto validating = Clock::now();
  vtkNew<vtkShapeSimCollectionValidator> validator;
  validator->GetValidator()->CopySettings(in.Settings);
  validator->SetStopAtFirstBad(!this->SkipBad);
  validator->SetMaximumKeptMegabytes(this->MaximumKeptMegabytes);
  vtkNew<vtkStringArray> names;
  for (vtkIdType i : in.Mine)
  {
    names->InsertNextValue(this->FileNames->GetValue(i));
  }
  validator->SetFileNames(names);
  this->Phase = Validating;
  this->PhaseSize = mine;
  // The validator's progress (after each file) as this filter's first half.
  auto validated = [this, &in, mine, &validator]()
  {
    const vtkIdType k = validator->GetCurrentFile();
    this->CurrentFile = in.Mine[static_cast<size_t>(k)];
    this->SetProgressText(this->FileNames->GetValue(this->CurrentFile).c_str());
    this->UpdateProgress(0.5 * static_cast<double>(k + 1) / static_cast<double>(mine));
  };
  vtkNew<vtkCallbackCommand> forwardProgress;
  forwardProgress->SetClientData(&validated);
  forwardProgress->SetCallback([](vtkObject*, unsigned long, void* client, void*)
    { (*static_cast<decltype(validated)*>(client))(); });
  validator->AddObserver(vtkCommand::ProgressEvent, forwardProgress);
  // Its errors are the rows' (reported below), not raised again here.
  vtkNew<vtkShapeSimErrorObserver> validatorErrors;
  validatorErrors->ObserveErrorsOf(validator);
  validator->Validate();
  in.ValidateSeconds = SecondsSince(validating);
  for (vtkIdType k = 0; k < mine; ++k)
  {
    FileRow& row = in.Rows[static_cast<size_t>(in.Mine[static_cast<size_t>(k)])];
    row.ValidateSeconds = validator->GetSeconds(k);
    row.Format = validator->GetFormat(k);
    const int status = validator->GetStatus(k);
    if (status == vtkShapeSimCollectionValidator::NotValidated)
    {
      continue;
    }
    const vtkShapeSimSurfaceReport& report = validator->GetReport(k);
    row.Defects = static_cast<int>(report.Defects.size());
    for (const auto& defect : report.Defects)
    {
      row.Notes += (row.Notes.empty() ? "" : "\n") + defect.Kind + " (" +
                   std::to_string(defect.Count) + "): " + defect.Action;
    }
    if (status == vtkShapeSimCollectionValidator::Bad)
    {
      row.Status = Invalid;
      row.Code = vtkShapeSimErrorCode::BadInput;
      row.Error = validator->GetFileErrorMessage(k);
    }
    else if (status == vtkShapeSimCollectionValidator::InternalFailure)
    {
      row.Status = InternalFailure;
      row.Code = vtkShapeSimErrorCode::InternalFailure;
      row.Error = validator->GetFileErrorMessage(k);
    }
  }

  // Stops with the first failure in input order, the same on every process.
  const auto stop = [&](vtkIdType first)
  {
    const FileRow& row = in.Rows[static_cast<size_t>(first)];
    WriteTable(table, this->FileNames, in.Rows, first, in.ValidateSeconds, in.DescribeSeconds);
    vtkErrorMacro(<< row.Error);
    this->SetErrorCode(row.Code);
    this->CurrentFile = -1;
    return 0;
  };
  in.ShareRows(controller);
  if (const vtkIdType first = in.FindStop(this->SkipBad); first >= 0)
  {
    return stop(first);
  }
  WriteTable(table, this->FileNames, in.Rows, -1, in.ValidateSeconds, 0.0);
  this->InvokeEvent(ValidatedEvent);

  // The usable files described, in input order.
  const auto describing = Clock::now();
  std::vector<vtkIdType> good;
  for (vtkIdType k = 0; k < mine; ++k)
  {
    if (validator->IsGood(k))
    {
      good.push_back(k);
    }
  }
  this->Phase = Describing;
  this->PhaseSize = static_cast<vtkIdType>(good.size());
  for (size_t g = 0; g < good.size(); ++g)
  {
    const vtkIdType k = good[g];
    const vtkIdType i = in.Mine[static_cast<size_t>(k)];
    const std::string path = this->FileNames->GetValue(i);
    FileRow& row = in.Rows[static_cast<size_t>(i)];
    const auto start = Clock::now();
    vtkSmartPointer<vtkPolyData> surface = validator->GetSurface(k);
    if (this->ShareEachFile && controller)
    {
      // Every process describes a piece, so all need the surface; a process
      // without it has the failure in its row, and every process goes on as
      // that failure says.
      const bool internal = validator->GetErrorCode() == vtkShapeSimErrorCode::InternalFailure;
      int local = surface ? 0 : (internal ? 2 : 1), worst = 0;
      controller->AllReduce(&local, &worst, 1, vtkCommunicator::MAX_OP);
      if (worst && surface)
      {
        if (worst == 2 || !this->SkipBad)
        {
          break;
        }
        continue;
      }
    }
    if (!surface)
    {
      // Read again (not kept in memory) and no longer valid: changed since.
      const bool internal = validator->GetErrorCode() == vtkShapeSimErrorCode::InternalFailure;
      row.Status = internal ? InternalFailure : Invalid;
      row.Code = internal ? vtkShapeSimErrorCode::InternalFailure : vtkShapeSimErrorCode::BadInput;
      row.Error = validatorErrors->GetLastError();
    }
    else
    {
      validator->ReleaseSurface(k);
      vtkNew<vtkShapeSimShapeDescriptor> descriptor;
      descriptor->SetResolution(this->Resolution);
      descriptor->SetNumberOfBins(this->NumberOfBins);
      descriptor->SetController(this->ShareEachFile ? controller : nullptr);
      descriptor->SetInputData(surface);
      vtkNew<vtkShapeSimErrorObserver> errors;
      errors->ObserveErrorsOf(descriptor);
      try
      {
        descriptor->Update();
        if (descriptor->GetErrorCode() != 0 || errors->HasErrors())
        {
          const bool bad = descriptor->GetErrorCode() == vtkShapeSimErrorCode::BadInput;
          row.Status = bad ? Undescribable : InternalFailure;
          row.Code = bad ? vtkShapeSimErrorCode::BadInput : vtkShapeSimErrorCode::InternalFailure;
          row.Error = path + ": " + errors->GetFirstError();
        }
        else
        {
          // A descriptor the matcher cannot use is ShapeSim's failure.
          std::string problem;
          if (!vtkShapeSimDescriptorMatching::Prepare(descriptor->GetOutput(), &problem))
          {
            row.Status = InternalFailure;
            row.Code = vtkShapeSimErrorCode::InternalFailure;
            row.Error = path + ": " + problem;
          }
          else
          {
            row.Status = Described;
            in.Descriptors[static_cast<size_t>(i)] = descriptor->GetOutput();
            if (this->KeepSurfaces)
            {
              in.Surfaces[static_cast<size_t>(i)] = surface;
            }
          }
        }
      }
      catch (const std::bad_alloc&)
      {
        row.Status = InternalFailure;
        row.Code = vtkShapeSimErrorCode::InternalFailure;
        row.Error = path + ": out of memory";
      }
    }
    row.DescribeSeconds = SecondsSince(start);
    this->CurrentFile = i;
    this->SetProgressText(path.c_str());
    this->UpdateProgress(0.5 + 0.5 * static_cast<double>(g + 1) / static_cast<double>(good.size()));
    if (row.Status == InternalFailure || (IsFailure(row.Status) && !this->SkipBad))
    {
      break; // the others' failures before it are found when the rows are shared
    }
  }
  in.DescribeSeconds = SecondsSince(describing);
  in.ShareRows(controller);
  if (const vtkIdType first = in.FindStop(this->SkipBad); first >= 0)
  {
    in.Descriptors.assign(static_cast<size_t>(n), nullptr);
    return stop(first);
  }

  // Every descriptor from the process that made it.
  if (controller && this->GatherDescriptors && !this->ShareEachFile)
  {
    for (vtkIdType i = 0; i < n; ++i)
    {
      const FileRow& row = in.Rows[static_cast<size_t>(i)];
      if (row.Status != Described)
      {
        continue;
      }
      vtkNew<vtkCharArray> bytes;
      if (row.Owner == rank)
      {
        ImageToBytes(in.Descriptors[static_cast<size_t>(i)], bytes);
      }
      controller->Broadcast(bytes, row.Owner);
      if (row.Owner != rank)
      {
        in.Descriptors[static_cast<size_t>(i)] = BytesToImage(bytes);
      }
      // Every process learns whether every process holds it.
      int held = in.Descriptors[static_cast<size_t>(i)] ? 1 : 0, all = 0;
      controller->AllReduce(&held, &all, 1, vtkCommunicator::MIN_OP);
      if (!all)
      {
        vtkErrorMacro(<< "cannot read the descriptor sent by process " << row.Owner);
        this->SetErrorCode(vtkShapeSimErrorCode::InternalFailure);
        WriteTable(table, this->FileNames, in.Rows, -1, in.ValidateSeconds, in.DescribeSeconds);
        this->CurrentFile = -1;
        return 0;
      }
    }
  }

  output->SetNumberOfBlocks(static_cast<unsigned int>(n));
  surfacesOut->SetNumberOfBlocks(this->KeepSurfaces ? static_cast<unsigned int>(n) : 0u);
  for (vtkIdType i = 0; i < n; ++i)
  {
    const auto block = static_cast<unsigned int>(i);
    output->SetBlock(block, in.Descriptors[static_cast<size_t>(i)]);
    output->GetMetaData(block)->Set(vtkCompositeDataSet::NAME(), this->FileNames->GetValue(i));
    if (this->KeepSurfaces)
    {
      surfacesOut->SetBlock(block, in.Surfaces[static_cast<size_t>(i)]);
      surfacesOut->GetMetaData(block)->Set(
        vtkCompositeDataSet::NAME(), this->FileNames->GetValue(i));
    }
  }
  in.Descriptors.clear();
  in.Surfaces.clear();
  WriteTable(table, this->FileNames, in.Rows, -1, in.ValidateSeconds, in.DescribeSeconds);
  this->CurrentFile = -1;
  return 1;
}

void vtkShapeSimCollectionDescriber::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileNames: " << this->FileNames << "\n";
  os << indent << "Owners: " << this->Owners << "\n";
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "NumberOfBins: " << this->NumberOfBins << "\n";
  os << indent << "SkipBad: " << this->SkipBad << "\n";
  os << indent << "GatherDescriptors: " << this->GatherDescriptors << "\n";
  os << indent << "ShareEachFile: " << this->ShareEachFile << "\n";
  os << indent << "KeepSurfaces: " << this->KeepSurfaces << "\n";
  os << indent << "MaximumKeptMegabytes: " << this->MaximumKeptMegabytes << "\n";
  os << indent << "Controller: " << this->Controller << "\n";
}
