#include "vtkShapeSimCollectionLabels.h"

#include "vtkIdList.h"
#include "vtkObjectFactory.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkStringArray.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkShapeSimCollectionLabels);

struct vtkShapeSimCollectionLabels::Internals
{
  std::map<std::string, std::string> LabelOfKey;
};

namespace
{
// A label CSV names files and classes: no line of one comes near this. A
// longer line (a binary file, /dev/zero) is refused as soon as it is seen,
// instead of being read whole into memory.
constexpr size_t MaximumLineLength = 1 << 20;

// std::getline that stops after MaximumLineLength characters: false at the
// end of the input, `tooLong` when the line did not end in time.
bool ReadLine(std::istream& in, std::string& line, bool& tooLong)
{
  line.clear();
  tooLong = false;
  std::istream::sentry ok(in, true);
  if (!ok)
  {
    return false;
  }
  std::streambuf* buffer = in.rdbuf();
  for (;;)
  {
    const int c = buffer->sbumpc();
    if (c == std::char_traits<char>::eof())
    {
      in.setstate(std::ios::eofbit);
      return !line.empty();
    }
    if (c == '\n')
    {
      return true;
    }
    if (line.size() == MaximumLineLength)
    {
      tooLong = true;
      return true;
    }
    line.push_back(static_cast<char>(c));
  }
}

std::vector<std::string> SplitCsvLine(const std::string& line)
{
  std::vector<std::string> fields;
  std::string field;
  std::istringstream stream(line);
  while (std::getline(stream, field, ','))
  {
    while (!field.empty() && (field.back() == '\r' || field.back() == ' '))
      field.pop_back();
    fields.push_back(field);
  }
  return fields;
}
}

vtkShapeSimCollectionLabels::vtkShapeSimCollectionLabels()
  : Internal(std::make_unique<Internals>())
{
  this->SetLabelBy("class");
}

vtkShapeSimCollectionLabels::~vtkShapeSimCollectionLabels()
{
  this->SetLabelBy(nullptr);
}

int vtkShapeSimCollectionLabels::Fail(const std::string& message)
{
  vtkErrorMacro(<< message);
  return 0;
}

int vtkShapeSimCollectionLabels::ReadFile(const char* name)
{
  const std::string csv = name ? name : "";
  this->FileName = csv;
  this->Internal->LabelOfKey.clear();
  std::ifstream in(csv);
  if (!in)
  {
    return this->Fail(csv + ": cannot be read");
  }
  std::string line;
  bool tooLong = false;
  const auto lineTooLong = [&](int number)
  {
    this->Internal->LabelOfKey.clear();
    return this->Fail(csv + ": line " + std::to_string(number) + " is longer than " +
                      std::to_string(MaximumLineLength) + " characters; not a label CSV");
  };
  if (!ReadLine(in, line, tooLong))
  {
    return this->Fail(csv + ": is empty; expected a header 'file,...,class'");
  }
  if (tooLong)
  {
    return lineTooLong(1);
  }
  const std::vector<std::string> header = SplitCsvLine(line);
  if (header.empty() || header[0] != "file")
  {
    return this->Fail(csv + ": first column must be 'file'");
  }
  std::vector<size_t> columns;
  for (const std::string& column : SplitCsvLine(this->LabelBy ? this->LabelBy : ""))
  {
    const auto found = std::find(header.begin(), header.end(), column);
    if (found == header.end())
    {
      return this->Fail(csv + ": has no column '" + column + "' (for --label-by)");
    }
    columns.push_back(static_cast<size_t>(found - header.begin()));
  }
  const std::filesystem::path folder = std::filesystem::path(csv).parent_path();
  int lineNumber = 1;
  while (ReadLine(in, line, tooLong))
  {
    ++lineNumber;
    if (tooLong)
    {
      return lineTooLong(lineNumber);
    }
    if (line.empty() || line == "\r")
      continue;
    const std::vector<std::string> fields = SplitCsvLine(line);
    std::string label;
    for (size_t c : columns)
    {
      if (c >= fields.size())
      {
        this->Internal->LabelOfKey.clear();
        return this->Fail(csv + ": line " + std::to_string(lineNumber) + " has too few columns");
      }
      label += (label.empty() ? "" : "/") + fields[c];
    }
    this->Internal
      ->LabelOfKey[vtkShapeSimShardedIndex::CanonicalKey((folder / fields[0]).string())] = label;
  }
  return 1;
}

const char* vtkShapeSimCollectionLabels::GetLabel(const char* file) const
{
  if (!file)
  {
    return nullptr;
  }
  const auto found = this->Internal->LabelOfKey.find(vtkShapeSimShardedIndex::CanonicalKey(file));
  return found == this->Internal->LabelOfKey.end() ? nullptr : found->second.c_str();
}

vtkIdType vtkShapeSimCollectionLabels::GetLabels(vtkStringArray* files,
  vtkStringArray* labels,
  vtkIdList* unlabelled) const
{
  if (unlabelled)
  {
    unlabelled->Reset();
  }
  if (!files || !labels)
  {
    return 0;
  }
  labels->Reset();
  vtkIdType missing = 0;
  for (vtkIdType i = 0; i < files->GetNumberOfValues(); ++i)
  {
    const char* label = this->GetLabel(files->GetValue(i).c_str());
    labels->InsertNextValue(label ? label : "");
    if (!label)
    {
      ++missing;
      if (unlabelled)
      {
        unlabelled->InsertNextId(i);
      }
    }
  }
  return missing;
}

int vtkShapeSimCollectionLabels::GetNumberOfLabelledFiles() const
{
  return static_cast<int>(this->Internal->LabelOfKey.size());
}

void vtkShapeSimCollectionLabels::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "LabelBy: " << (this->LabelBy ? this->LabelBy : "(none)") << "\n";
  os << indent << "FileName: " << this->FileName << "\n";
  os << indent << "NumberOfLabelledFiles: " << this->GetNumberOfLabelledFiles() << "\n";
}
