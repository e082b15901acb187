#include "vtkShapeSimOutputWindow.h"

#include "vtkLogger.h"
#include "vtkObjectFactory.h"

#include <cctype>
#include <regex>

vtkStandardNewMacro(vtkShapeSimOutputWindow);

void vtkShapeSimOutputWindow::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Messages: " << this->Messages.size() << "\n";
  os << indent << "FoldIntoErrors: " << this->FoldIntoErrors << "\n";
}

vtkShapeSimOutputWindow* vtkShapeSimOutputWindow::GetCapturingInstance()
{
  auto* current = vtkShapeSimOutputWindow::SafeDownCast(vtkOutputWindow::GetInstance());
  if (!current)
  {
    vtkShapeSimOutputWindow* window = vtkShapeSimOutputWindow::New();
    window->SetDisplayModeToNever();
    vtkOutputWindow::SetInstance(window);
    window->Delete(); // SetInstance holds the reference
    current = window;
    // vtkErrorMacro also logs through vtkLogger, which prints on stderr by
    // default (one "ERR|" line per message, beside the output window's text).
    vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
  }
  return current;
}

void vtkShapeSimOutputWindow::DisplayText(const char* text)
{
  const std::string line = Fold(text ? text : "");
  if (line.empty())
  {
    return;
  }
  const std::lock_guard<std::mutex> hold(this->Lock);
  switch (this->GetCurrentMessageType())
  {
    case MESSAGE_TYPE_ERROR:
      this->LastError = line;
      break;
    case MESSAGE_TYPE_WARNING:
    case MESSAGE_TYPE_GENERIC_WARNING:
      this->LastWarning = line;
      break;
    default:
      break;
  }
  this->Messages.push_back(line);
  if (this->Messages.size() > 32)
  {
    this->Messages.pop_front();
  }
}

std::string vtkShapeSimOutputWindow::GetLastMessage() const
{
  return this->LastError.empty() ? this->LastWarning : this->LastError;
}

std::string vtkShapeSimOutputWindow::Fold(const std::string& text)
{
  // "ERROR: In /path/file.cxx, line 123\nvtkClass (0x55d0c0): message\n\n"
  static const std::regex header(
    R"(^\s*(ERROR|Warning|Generic Warning|Debug): In [^\n]*, line \d+\s*)");
  static const std::regex address(R"( \(0x[0-9a-fA-F]+\))");
  std::string folded = std::regex_replace(text, header, "");
  folded = std::regex_replace(folded, address, "");
  std::string line;
  bool space = false;
  for (char c : folded)
  {
    if (std::isspace(static_cast<unsigned char>(c)))
    {
      space = !line.empty();
      continue;
    }
    if (space)
    {
      line += ' ';
      space = false;
    }
    line += c;
  }
  if (line.size() > 300)
  {
    line = line.substr(0, 297) + "...";
  }
  return line;
}
