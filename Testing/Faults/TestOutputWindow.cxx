// vtkShapeSimOutputWindow: VTK's error text, including the multi-line dump
// of a failed pipeline request, is captured on one line and never printed.
#include "vtkShapeSimOutputWindow.h"

#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLPolyDataWriter.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace
{
// Runs `work` with stderr going to a file; returns what was written there.
template<typename Work>
std::string CaptureStderr(Work work)
{
  const std::string path = std::string(SHAPESIM_TEST_OUTPUT) + "/output-window-stderr-" +
                           std::to_string(getpid()) + ".txt";
  fflush(stderr);
  std::cerr.flush();
  const int saved = dup(2);
  FILE* file = fopen(path.c_str(), "w");
  dup2(fileno(file), 2);
  work();
  fflush(stderr);
  std::cerr.flush();
  dup2(saved, 2);
  close(saved);
  fclose(file);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::remove(path.c_str());
  return text.str();
}
}

TEST(OutputWindow, UnobservedVtkErrorsAreCapturedOnOneLineAndNotPrinted)
{
  vtkShapeSimOutputWindow* window = vtkShapeSimOutputWindow::GetCapturingInstance();
  ASSERT_EQ(vtkOutputWindow::GetInstance(), window);
  const std::string printed = CaptureStderr(
    []
    {
      // A reader on a missing file: vtkXMLReader's error, then the
      // executive's "returned failure for request: vtkInformation (...)" dump.
      vtkNew<vtkXMLPolyDataReader> reader;
      reader->SetFileName("/nonexistent/shapesim/none.vtp");
      reader->Update();
      // A writer into a folder that does not exist.
      vtkNew<vtkPolyData> empty;
      vtkNew<vtkXMLPolyDataWriter> writer;
      writer->SetInputData(empty);
      writer->SetFileName("/nonexistent/shapesim/out.vtp");
      writer->Write();
    });
  EXPECT_EQ(printed, "");
  ASSERT_GE(window->GetMessages().size(), 2u);
  for (const std::string& message : window->GetMessages())
  {
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_LE(message.size(), 300u);
    EXPECT_EQ(message.find("ERROR: In "), std::string::npos) << message;
  }
  const std::string last = window->GetLastMessage();
  EXPECT_NE(last.find("vtkXMLPolyDataWriter"), std::string::npos) << last;
}

TEST(OutputWindow, FoldsVtkMessageText)
{
  EXPECT_EQ(vtkShapeSimOutputWindow::Fold(
              "ERROR: In /build/vtk/IO/XML/vtkXMLWriter.cxx, line 649\n"
              "vtkXMLPolyDataWriter (0x5601c2e0fe40): Error opening output file \"x.vtp\"\n\n"),
    "vtkXMLPolyDataWriter: Error opening output file \"x.vtp\"");
  EXPECT_EQ(vtkShapeSimOutputWindow::Fold("a\n  Debug: Off\n\tModified Time: 14\n"),
    "a Debug: Off Modified Time: 14");
  EXPECT_EQ(vtkShapeSimOutputWindow::Fold(std::string(1000, 'x')).size(), 300u);
}
