#include "CollectionSupport.h"
#include "MpiSupport.h"

#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkShapeSimCollectionLabels.h"
#include "vtkShapeSimContactSheet.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimMatrixHeatMap.h"
#include "vtkShapeSimShardedIndex.h"
#include "vtkShapeSimSurfaceLoader.h"
#include "vtkStringArray.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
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
void ConfigureDescriber(vtkShapeSimCollectionDescriber* describer,
  const std::vector<std::string>& files,
  int resolution,
  int bins,
  bool skipBad)
{
  vtkNew<vtkStringArray> names;
  for (const std::string& file : files)
  {
    names->InsertNextValue(file);
  }
  describer->SetFileNames(names);
  describer->SetResolution(resolution);
  describer->SetNumberOfBins(bins);
  describer->SetSkipBad(skipBad);
  describer->SetController(mpi::Controller());
  ConfigureValidator(describer->GetValidator());
}

void ConfigureDescriber(vtkShapeSimCollectionDescriber* describer,
  vtkStringArray* files,
  int resolution,
  int bins,
  bool skipBad)
{
  describer->SetFileNames(files);
  describer->SetResolution(resolution);
  describer->SetNumberOfBins(bins);
  describer->SetSkipBad(skipBad);
  describer->SetController(mpi::Controller());
  ConfigureValidator(describer->GetValidator());
}

void AddMatcherOptions(CLI::App* sub, MatcherOptions& options)
{
  {
    vtkNew<vtkShapeSimDescriptorMatcher> defaults;
    options.SymmetryTolerance = defaults->GetSymmetryTolerance();
    options.SweepStep = defaults->GetSweepStep();
  }
  sub->add_flag("--allow-reflection", options.AllowReflection, "Let mirror images match");
  sub
    ->add_option("--refine",
      options.Refine,
      "Pose refinement after the flip search: rigid (rotation and shift), rotation, or none")
    ->capture_default_str()
    ->check(CLI::IsMember({ "rigid", "rotation", "none" }));
  sub
    ->add_option("--symmetry-tolerance",
      options.SymmetryTolerance,
      "Relative difference of principal moments below which their axes are interchangeable")
    ->capture_default_str()
    ->check(CLI::Range(0.0, 1.0));
  sub
    ->add_option("--sweep-step,--angle-step",
      options.SweepStep,
      "Degrees between the rotations tried about the axis of a near-cylindrical pair")
    ->capture_default_str()
    ->check(CLI::Range(1.0, 90.0));
  sub
    ->add_option("--pose-criterion",
      options.PoseCriterion,
      "What ranks candidate poses: dv (symmetric difference, the paper's) or nve")
    ->capture_default_str()
    ->check(CLI::IsMember({ "dv", "nve" }));
}

void ConfigureMatcher(vtkShapeSimDescriptorMatcher* matcher, const MatcherOptions& options)
{
  matcher->SetAllowReflection(options.AllowReflection);
  matcher->SetRefinePose(options.Refine != "none");
  matcher->SetRefineTranslation(options.Refine == "rigid");
  matcher->SetSymmetryTolerance(options.SymmetryTolerance);
  matcher->SetSweepStep(options.SweepStep);
  matcher->SetPoseCriterion(options.PoseCriterion == "nve"
                              ? vtkShapeSimDescriptorMatcher::VolumeError
                              : vtkShapeSimDescriptorMatcher::OutsideFractions);
}

std::vector<size_t> FilesWithStatus(vtkTable* status, int which)
{
  std::vector<size_t> files;
  vtkDataArray* column = vtkDataArray::SafeDownCast(status->GetColumnByName("status"));
  for (vtkIdType i = 0; column && i < column->GetNumberOfTuples(); ++i)
  {
    if (static_cast<int>(column->GetTuple1(i)) == which)
    {
      files.push_back(static_cast<size_t>(i));
    }
  }
  return files;
}

namespace
{
// The progress bars and logs of a describer's run (RunDescriber).
class DescriberLog
{
public:
  DescriberLog(const CommonOptions& options,
    vtkShapeSimCollectionDescriber* describer,
    const char* describing)
    : Options(options)
    , Describer(describer)
    , Describing(describing)
  {
    this->Tags[0] =
      describer->AddObserver(vtkCommand::ProgressEvent, this, &DescriberLog::OnProgress);
    this->Tags[1] = describer->AddObserver(
      vtkShapeSimCollectionDescriber::ValidatedEvent, this, &DescriberLog::OnValidated);
  }
  ~DescriberLog()
  {
    this->EndBar();
    this->Describer->RemoveObserver(this->Tags[0]);
    this->Describer->RemoveObserver(this->Tags[1]);
  }
  DescriberLog(const DescriberLog&) = delete;
  DescriberLog& operator=(const DescriberLog&) = delete;

  // "skipped: ..." for the files that failed after validation.
  void LogLateSkips(bool onlyMine)
  {
    vtkTable* table = this->Describer->GetStatusTable();
    auto* errors = vtkStringArray::SafeDownCast(table->GetColumnByName("error"));
    auto* owners = vtkDataArray::SafeDownCast(table->GetColumnByName("owner"));
    for (int status :
      { vtkShapeSimCollectionDescriber::Invalid, vtkShapeSimCollectionDescriber::Undescribable })
    {
      for (size_t i : FilesWithStatus(table, status))
      {
        const auto row = static_cast<vtkIdType>(i);
        if (this->Logged.count(i) || (onlyMine && owners->GetTuple1(row) != mpi::Rank()))
        {
          continue;
        }
        Log(this->Options, "skipped: " + errors->GetValue(row));
      }
    }
  }

private:
  void EndBar()
  {
    if (this->Bar)
    {
      this->Bar->Done();
      this->Bar.reset();
    }
  }

  void OnProgress(vtkObject*, unsigned long, void*)
  {
    const vtkIdType file = this->Describer->GetCurrentFile();
    const int phase = this->Describer->GetPhase();
    if (file < 0 || (file == this->LastFile && phase == this->BarPhase))
    {
      return; // the pipeline's own 0 and 1
    }
    if (phase != this->BarPhase)
    {
      this->EndBar();
      this->BarPhase = phase;
      this->Bar = std::make_unique<ProgressBar>(this->Options,
        phase == vtkShapeSimCollectionDescriber::Validating ? "validating" : this->Describing,
        static_cast<size_t>(this->Describer->GetPhaseSize()));
    }
    this->LastFile = file;
    const char* text = this->Describer->GetProgressText();
    this->Bar->Step(text ? text : "");
  }

  // Every process's bad files, once all are validated.
  void OnValidated(vtkObject*, unsigned long, void*)
  {
    this->EndBar();
    vtkTable* table = this->Describer->GetStatusTable();
    auto* errors = vtkStringArray::SafeDownCast(table->GetColumnByName("error"));
    const std::vector<size_t> bad = FilesWithStatus(table, vtkShapeSimCollectionDescriber::Invalid);
    for (size_t i : bad)
    {
      this->Logged.insert(i);
      Log(this->Options, "skipped: " + errors->GetValue(static_cast<vtkIdType>(i)));
    }
    const vtkIdType mine = this->Describer->GetPhaseSize();
    if (mine > 0)
    {
      const double seconds =
        vtkDataArray::SafeDownCast(table->GetFieldData()->GetArray("ValidateSeconds"))
          ->GetTuple1(0);
      Log(this->Options,
        "validated " + std::to_string(mine) + " files in " + std::to_string(seconds) + " s (" +
          std::to_string(bad.size()) + " skipped)");
    }
  }

  const CommonOptions& Options;
  vtkShapeSimCollectionDescriber* Describer;
  std::string Describing;
  unsigned long Tags[2] = { 0, 0 };
  std::unique_ptr<ProgressBar> Bar;
  int BarPhase = -1;
  vtkIdType LastFile = -1;
  std::set<size_t> Logged;
};
}

void RunDescriber(const CommonOptions& options,
  vtkShapeSimCollectionDescriber* describer,
  const char* describing,
  bool onlyMine)
{
  DescriberLog log(options, describer, describing);
  mpi::Collectively([&] { RunAlgorithm(describer); });
  log.LogLateSkips(onlyMine);
}

void DescribeCollection(const CommonOptions& common,
  const CollectionOptions& options,
  DescribedCollection& shapes)
{
  vtkStringArray* files = shapes.Files;
  vtkNew<vtkIdList> unlabelled; // with SkipBad only skipped files may lack a label
  shapes.Resolution = options.Resolution;
  mpi::Collectively(
    [&]
    {
      if (!options.Index.empty())
      {
        shapes.Resolution = ReadIndexEntries(options.Index, files, shapes.Descriptors);
      }
      else
      {
        for (const std::string& file : ExpandInputs(options.Inputs))
        {
          files->InsertNextValue(file);
        }
      }
      if (files->GetNumberOfValues() < 2)
      {
        throw UsageError("matrix needs at least two shapes");
      }
      vtkIdList* missing = options.SkipBad && options.Index.empty() ? unlabelled.Get() : nullptr;
      if (!options.Labels.empty())
      {
        ReadLabels(options.Labels, options.LabelBy, files, shapes.Labels, missing);
      }
      if (!options.Labels.empty() && !options.UnseenBy.empty())
      {
        ReadLabels(options.Labels, options.UnseenBy, files, shapes.Sources, missing);
      }
    });
  if (!options.Index.empty())
  {
    return;
  }
  // Each shape once; with SkipBad the bad ones are left out of every
  // column, the others kept in input order.
  const vtkIdType given = files->GetNumberOfValues();
  vtkNew<vtkShapeSimCollectionDescriber> describer;
  ConfigureDescriber(describer, files, options.Resolution, options.Bins, options.SkipBad);
  RunDescriber(common, describer, "describing");
  vtkTable* status = describer->GetStatusTable();
  shapes.ValidateSeconds = status->GetFieldData()->GetArray("ValidateSeconds")->GetTuple1(0);
  mpi::Collectively(
    [&]
    {
      for (vtkIdType u = 0; u < unlabelled->GetNumberOfIds(); ++u)
      {
        if (status->GetValueByName(unlabelled->GetId(u), "status").ToInt() !=
            vtkShapeSimCollectionDescriber::Invalid)
        {
          throw InputError(
            files->GetValue(unlabelled->GetId(u)), "has no label in " + options.Labels);
        }
      }
    });
  shapes.Skipped = SkippedFilesJson(status, files);
  vtkNew<vtkIdList> kept;
  describer->GetDescribed(shapes.Descriptors, kept);
  for (vtkStringArray* column : { files, shapes.Labels.Get(), shapes.Sources.Get() })
  {
    KeepValues(column, kept);
  }
  mpi::Collectively(
    [&]
    {
      if (files->GetNumberOfValues() < 2)
      {
        throw UsageError("matrix needs at least two shapes; " +
                         std::to_string(shapes.Skipped.size()) + " of " + std::to_string(given) +
                         " files were skipped");
      }
    });
}

void RunAlgorithm(vtkAlgorithm* algorithm)
{
  UpdateOrThrow(algorithm, std::string());
}

void ReadLabels(const std::string& csv,
  const std::string& by,
  vtkStringArray* files,
  vtkStringArray* labels,
  vtkIdList* unlabelled)
{
  vtkNew<vtkShapeSimCollectionLabels> table;
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(table);
  table->SetLabelBy(by.c_str());
  if (!table->ReadFile(csv.c_str()))
  {
    throw InputError(std::string(), errors->GetFirstError());
  }
  vtkNew<vtkIdList> missing;
  if (table->GetLabels(files, labels, missing) > 0 && !unlabelled)
  {
    throw InputError(files->GetValue(missing->GetId(0)), "has no label in " + csv);
  }
  for (vtkIdType m = 0; unlabelled && m < missing->GetNumberOfIds(); ++m)
  {
    unlabelled->InsertNextId(missing->GetId(m));
  }
}

void KeepValues(vtkStringArray* column, vtkIdList* kept)
{
  vtkNew<vtkStringArray> subset; // (GetTuples does not allocate)
  if (column->GetNumberOfValues() > 0)
  {
    subset->SetNumberOfValues(kept->GetNumberOfIds());
    column->GetTuples(kept, subset);
  }
  column->DeepCopy(subset);
}

int ReadIndexEntries(const std::string& path,
  vtkStringArray* files,
  vtkMultiBlockDataSet* descriptors)
{
  vtkNew<vtkShapeSimShardedIndex> index;
  vtkNew<vtkShapeSimErrorObserver> indexErrors;
  indexErrors->ObserveErrorsOf(index);
  index->AddFileName(path.c_str());
  vtkNew<vtkTable> entries;
  if (!index->OpenForReading() || !index->ReadEntries(entries, descriptors))
  {
    ThrowFailure(index->GetErrorCode(), indexErrors->GetLastError(), "");
  }
  files->DeepCopy(entries->GetColumnByName("key"));
  return index->GetResolution();
}

namespace
{
// A change whose file is described (and put) by the rank of its shard.
bool Described(int change)
{
  return change == vtkShapeSimShardedIndex::Added || change == vtkShapeSimShardedIndex::Updated;
}
}

void OwnersOfChanges(vtkTable* changes, vtkIntArray* owners)
{
  auto* change = vtkIntArray::SafeDownCast(changes->GetColumnByName("change"));
  owners->SetNumberOfValues(changes->GetNumberOfRows());
  for (vtkIdType i = 0; i < owners->GetNumberOfValues(); ++i)
  {
    owners->SetValue(i, Described(change->GetValue(i)) ? mpi::Rank() : -1);
  }
}

void AddDescribeSeconds(vtkTable* changes, vtkTable* status)
{
  auto* change = vtkIntArray::SafeDownCast(changes->GetColumnByName("change"));
  vtkNew<vtkDoubleArray> seconds;
  seconds->SetName("describe_seconds");
  seconds->SetNumberOfValues(changes->GetNumberOfRows());
  for (vtkIdType row = 0; row < changes->GetNumberOfRows(); ++row)
  {
    seconds->SetValue(row,
      Described(change->GetValue(row)) ? status->GetValueByName(row, "describe_seconds").ToDouble()
                                       : 0.0);
  }
  changes->AddColumn(seconds);
}

std::string HeatMapPng(vtkTable* scores,
  vtkStringArray* files,
  vtkIntArray* groups,
  vtkStringArray* labels,
  const std::string& title,
  const std::string& path)
{
  vtkNew<vtkStringArray> shortNames;
  vtkShapeSimMatrixHeatMap::FolderAndStemNames(files, shortNames);
  vtkNew<vtkShapeSimMatrixHeatMap> heatMap;
  heatMap->SetInputData(scores);
  heatMap->SetNames(shortNames);
  heatMap->SetGroups(groups && groups->GetNumberOfValues() > 0 ? groups : nullptr);
  heatMap->SetClassLabels(labels && labels->GetNumberOfValues() > 0 ? labels : nullptr);
  heatMap->SetTitle(title.c_str());
  UpdateOrThrow(heatMap, std::string(), "heat map: ");
  return PngBytes(heatMap->GetOutput(), path);
}

CollectiveIndexCalls::CollectiveIndexCalls(vtkShapeSimShardedIndex* index)
  : Index(index)
{
  this->Errors->ObserveErrorsOf(index);
}

void CollectiveIndexCalls::operator()(const std::function<bool()>& call, bool atFile) const
{
  long long at = 0;
  mpi::Collectively(
    [&]
    {
      if (!call())
      {
        at = this->Index->GetFailedFile();
        ThrowFailure(this->Index->GetErrorCode(), this->Errors->GetLastError(), "");
      }
    },
    atFile ? &at : nullptr);
}

std::unique_ptr<OutputFolder> WriteSearchFolder(const CommonOptions& options,
  const std::string& directory,
  vtkPolyData* querySurface,
  vtkTable* results,
  const std::string& index,
  nlohmann::json& report)
{
  namespace fs = std::filesystem;
  auto folder = std::make_unique<OutputFolder>(directory);
  folder->Write("results.csv", SearchResultsCsv(report["results"]));
  // Query and results in the query's frame (vtkShapeSimContactSheet).
  const std::string query = report["query"].get<std::string>();
  vtkNew<vtkShapeSimContactSheet> sheet;
  vtkNew<vtkShapeSimSurfaceLoader> loader;
  ConfigureValidator(loader->GetValidator());
  vtkNew<vtkStringArray> missing, reasons;
  sheet->SetSearchResults(querySurface, query.c_str(), results, loader, missing, reasons);
  LogValues(options, "results.png: left out ", reasons);
  sheet->SetTitle(("search: " + fs::path(query).filename().string() + " in " +
                   fs::path(index).filename().string() + " (" +
                   std::to_string(report["entries"].get<size_t>()) + " shapes)")
                    .c_str());
  // A sheet that cannot be drawn is ours to fix, whatever its code.
  vtkNew<vtkShapeSimErrorObserver> errors;
  errors->ObserveErrorsOf(sheet);
  sheet->Update();
  if (sheet->GetErrorCode() != 0 || errors->HasErrors())
  {
    ThrowFailure(vtkShapeSimErrorCode::InternalFailure,
      errors->GetFirstError(),
      std::string(),
      "results.png: ");
  }
  folder->Write(
    "results.png", PngBytes(sheet->GetOutput(), (fs::path(directory) / "results.png").string()));
  if (missing->GetNumberOfValues() > 0)
  {
    report["picture_missing"] = StringsJson(missing);
  }
  folder->Write("results.json", JsonText(report) + "\n");
  return folder;
}

std::vector<std::string> ShardFileNames(vtkShapeSimShardedIndex* index)
{
  std::vector<std::string> files;
  for (int s = 0; s < index->GetNumberOfShards(); ++s)
  {
    files.emplace_back(index->GetShardFileName(s));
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
