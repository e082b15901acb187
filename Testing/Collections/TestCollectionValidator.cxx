// vtkShapeSimCollectionValidator: every file of a collection read and
// validated before any is described; stops at the first bad file or records
// each; the validated surfaces kept within a memory budget, read again past it.
#include "vtkShapeSimCollectionValidator.h"
#include "vtkShapeSimErrorCode.h"
#include "vtkShapeSimErrorObserver.h"
#include "vtkShapeSimSurfaceValidator.h"
#include "vtkShapeSimWindingNumber.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkIdList.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace
{
const fs::path Out =
  fs::path(SHAPESIM_TEST_OUTPUT) / ("collection_validator-" + std::to_string(getpid()));

class CollectionValidator : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    fs::remove_all(Out);
    fs::create_directories(Out);
    std::ofstream(Out / "tetra.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                        "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    std::ofstream(Out / "cube.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                       "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                                       "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\n"
                                       "f 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    // The cube without its top: open, kept by winding number when allowed.
    std::ofstream(Out / "open.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                       "v 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                                       "f 1 4 3 2\nf 1 2 6 5\n"
                                       "f 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    std::ofstream(Out / "broken.stl") << "solid broken\nfacet normal 0 0 1\nouter loop\n";
    std::ofstream(Out / "points.obj") << "v 0 0 0\nv 1 0 0\n";
  }
  static void TearDownTestSuite() { fs::remove_all(Out); }

  static vtkSmartPointer<vtkStringArray> Files(const std::vector<std::string>& names)
  {
    vtkNew<vtkStringArray> files;
    for (const auto& name : names)
    {
      files->InsertNextValue((Out / name).string());
    }
    return files.Get();
  }

  static std::vector<vtkIdType> BadFiles(vtkShapeSimCollectionValidator* validator)
  {
    vtkNew<vtkIdList> bad;
    validator->GetBadFiles(bad);
    return std::vector<vtkIdType>(bad->begin(), bad->end());
  }
};
}

TEST_F(CollectionValidator, StopsAtTheFirstBadFileInOrder)
{
  vtkNew<vtkShapeSimCollectionValidator> validator;
  vtkNew<vtkShapeSimErrorObserver> validatorErrors;
  validatorErrors->ObserveErrorsOf(validator);
  validator->SetFileNames(Files({ "tetra.obj", "broken.stl", "cube.obj", "points.obj" }));
  // A ProgressEvent after each file validated, naming it.
  std::vector<std::pair<vtkIdType, double>> calls;
  vtkNew<vtkCallbackCommand> progress;
  progress->SetClientData(&calls);
  progress->SetCallback(
    [](vtkObject* caller, unsigned long, void* client, void* fraction)
    {
      static_cast<std::vector<std::pair<vtkIdType, double>>*>(client)->emplace_back(
        static_cast<vtkShapeSimCollectionValidator*>(caller)->GetCurrentFile(),
        *static_cast<double*>(fraction));
    });
  validator->AddObserver(vtkCommand::ProgressEvent, progress);
  EXPECT_FALSE(validator->Validate());
  ASSERT_EQ(calls.size(), 2u);
  EXPECT_EQ(calls[0], std::make_pair(vtkIdType(0), 0.25));
  EXPECT_EQ(calls[1], std::make_pair(vtkIdType(1), 0.5));
  EXPECT_EQ(validator->GetCurrentFile(), -1);
  EXPECT_STREQ(validator->GetFileName(1), (Out / "broken.stl").string().c_str());
  EXPECT_EQ(validator->GetFileName(4), nullptr);
  EXPECT_EQ(validator->GetFirstBad(), 1);
  EXPECT_EQ(validator->GetStatus(0), vtkShapeSimCollectionValidator::Good);
  EXPECT_EQ(validator->GetStatus(1), vtkShapeSimCollectionValidator::Bad);
  EXPECT_EQ(validator->GetStatus(2), vtkShapeSimCollectionValidator::NotValidated);
  EXPECT_EQ(BadFiles(validator), std::vector<vtkIdType>({ 1 }));
  EXPECT_EQ(validator->GetErrorCode(), static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput));
  EXPECT_EQ(validatorErrors->GetLastError().rfind((Out / "broken.stl").string() + ": ", 0), 0u)
    << validatorErrors->GetLastError();
  EXPECT_EQ(validator->GetFileErrorMessage(1), validatorErrors->GetLastError());
  EXPECT_FALSE(validator->GetDefect(1).empty());
  EXPECT_FALSE(validator->GetSurface(1));
  ASSERT_TRUE(validator->GetSurface(0));
  EXPECT_EQ(validator->GetSurface(0)->GetNumberOfPolys(), 4);
  EXPECT_NEAR(validator->GetReport(0).Volume, 1.0 / 6.0, 1e-12);
}

TEST_F(CollectionValidator, RecordsEveryBadFileWhenAskedTo)
{
  vtkNew<vtkShapeSimCollectionValidator> validator;
  vtkNew<vtkShapeSimErrorObserver> validatorErrors;
  validatorErrors->ObserveErrorsOf(validator);
  validator->StopAtFirstBadOff();
  validator->SetFileNames(
    Files({ "tetra.obj", "broken.stl", "cube.obj", "points.obj", "open.obj" }));
  EXPECT_TRUE(validator->Validate());
  EXPECT_EQ(BadFiles(validator), std::vector<vtkIdType>({ 1, 3, 4 }));
  EXPECT_EQ(validator->GetNumberOfGoodFiles(), 2);
  EXPECT_NE(validator->GetDefect(3).find("no faces"), std::string::npos) << validator->GetDefect(3);
  EXPECT_EQ(validator->GetErrorCode(), 0u);

  // The prototype's settings are every file's: with the winding-number
  // fallback the open cube is kept, its missing top filled (closed again);
  // without the fills, flagged for the winding number.
  vtkNew<vtkShapeSimCollectionValidator> fallback;
  fallback->GetValidator()->SetWindingNumberFallback(true);
  fallback->SetFileNames(Files({ "open.obj", "cube.obj" }));
  EXPECT_TRUE(fallback->Validate());
  ASSERT_TRUE(fallback->IsGood(0));
  EXPECT_FALSE(fallback->GetReport(0).InsideOutsideByWindingNumber);
  EXPECT_NEAR(fallback->GetReport(0).Volume, 1.0, 1e-12);
  EXPECT_FALSE(fallback->GetReport(1).InsideOutsideByWindingNumber);
  fallback->GetValidator()->SetFillLargeHoles(false);
  EXPECT_TRUE(fallback->Validate());
  ASSERT_TRUE(fallback->IsGood(0));
  EXPECT_TRUE(fallback->GetReport(0).InsideOutsideByWindingNumber);
  EXPECT_TRUE(vtkShapeSimWindingNumber::IsFlagged(fallback->GetSurface(0)));
}

TEST_F(CollectionValidator, SurfacesBeyondTheBudgetAreReadAgain)
{
  vtkNew<vtkShapeSimCollectionValidator> kept;
  kept->SetFileNames(Files({ "tetra.obj", "cube.obj" }));
  ASSERT_TRUE(kept->Validate());
  EXPECT_GT(kept->GetKeptMegabytes(), 0.0);
  vtkSmartPointer<vtkPolyData> first = kept->GetSurface(1);
  EXPECT_EQ(kept->GetSurface(1), first); // the kept one
  kept->ReleaseSurface(0);
  kept->ReleaseSurface(1);
  EXPECT_EQ(kept->GetKeptMegabytes(), 0.0);

  vtkNew<vtkShapeSimCollectionValidator> none;

  vtkNew<vtkShapeSimErrorObserver> noneErrors;

  noneErrors->ObserveErrorsOf(none);
  none->SetMaximumKeptMegabytes(0.0);
  none->SetFileNames(Files({ "tetra.obj", "cube.obj" }));
  ASSERT_TRUE(none->Validate());
  EXPECT_EQ(none->GetKeptMegabytes(), 0.0);
  vtkSmartPointer<vtkPolyData> again = none->GetSurface(1);
  ASSERT_TRUE(again);
  EXPECT_NE(again, first);
  EXPECT_EQ(again->GetNumberOfPolys(), first->GetNumberOfPolys());
  EXPECT_EQ(again->GetNumberOfPoints(), first->GetNumberOfPoints());

  // A file that changed into a bad one since validation is reported then.
  const fs::path changing = Out / "changing.obj";
  fs::copy_file(Out / "cube.obj", changing, fs::copy_options::overwrite_existing);
  vtkNew<vtkStringArray> changed;
  changed->InsertNextValue(changing.string());
  none->SetFileNames(changed);
  ASSERT_TRUE(none->Validate());
  std::ofstream(changing, std::ios::trunc) << "v 0 0 0\n";
  EXPECT_FALSE(none->GetSurface(0));
  EXPECT_EQ(none->GetErrorCode(), static_cast<unsigned long>(vtkShapeSimErrorCode::BadInput));
  EXPECT_NE(noneErrors->GetLastError().find("changing.obj"), std::string::npos);

  std::ostringstream print;
  none->Print(print);
  EXPECT_NE(print.str().find("MaximumKeptMegabytes: 0"), std::string::npos) << print.str();
}
