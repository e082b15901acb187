// VTK's output window for shapesim: VTK's own error, warning and debug text
// is captured, folded onto one line each, and never printed. A command's
// failure reaches stderr as ShapeSim's one line; with --verbose that line
// also carries VTK's last message.
#ifndef vtkShapeSimOutputWindow_h
#define vtkShapeSimOutputWindow_h

#include "vtkOutputWindow.h"

#include <deque>
#include <mutex>
#include <string>

class vtkShapeSimOutputWindow : public vtkOutputWindow
{
public:
  static vtkShapeSimOutputWindow* New();
  vtkTypeMacro(vtkShapeSimOutputWindow, vtkOutputWindow);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Makes an instance VTK's output window (the first time) and returns it;
  // also stops vtkLogger, which VTK feeds the same messages, writing to
  // stderr.
  static vtkShapeSimOutputWindow* GetCapturingInstance();

  // Everything VTK displays ends here (DisplayErrorText and the others call
  // it): kept, folded, never printed.
  void DisplayText(const char* text) override;

  // The messages so far, oldest first, each on one line; the last 32 are kept.
  const std::deque<std::string>& GetMessages() const { return this->Messages; }
  // The last error, or if there was none the last warning; empty if neither.
  std::string GetLastMessage() const;

  // Whether the program's error line should carry GetLastMessage (--verbose).
  vtkSetMacro(FoldIntoErrors, bool);
  vtkGetMacro(FoldIntoErrors, bool);

  // `text` on one line: without VTK's "ERROR: In <file>, line <n>" header and
  // the object's address, whitespace runs as one space, at most 300 bytes.
  static std::string Fold(const std::string& text);

protected:
  vtkShapeSimOutputWindow() = default;
  ~vtkShapeSimOutputWindow() override = default;

private:
  vtkShapeSimOutputWindow(const vtkShapeSimOutputWindow&) = delete;
  void operator=(const vtkShapeSimOutputWindow&) = delete;

  // compare reads and validates A and B on two threads.
  std::mutex Lock;
  std::deque<std::string> Messages;
  std::string LastError;
  std::string LastWarning;
  bool FoldIntoErrors = false;
};

#endif
