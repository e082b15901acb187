#include "vtkShapeSimErrorObserver.h"

#include "vtkAlgorithm.h"
#include "vtkExecutive.h"
#include "vtkObject.h"
#include "vtkObjectFactory.h"

vtkStandardNewMacro(vtkShapeSimErrorObserver);

void vtkShapeSimErrorObserver::ObserveErrorsOf(vtkObject* object)
{
  if (object)
  {
    object->AddObserver(vtkCommand::ErrorEvent, this);
    object->AddObserver(vtkCommand::WarningEvent, this);
  }
  if (auto* algorithm = vtkAlgorithm::SafeDownCast(object))
  {
    algorithm->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, this);
  }
}

void vtkShapeSimErrorObserver::Execute(vtkObject* caller, unsigned long eventId, void* callData)
{
  if (vtkExecutive::SafeDownCast(caller))
  {
    return;
  }
  std::string text = callData ? static_cast<const char*>(callData) : "";
  while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
  {
    text.pop_back();
  }
  (eventId == vtkCommand::ErrorEvent ? this->Errors : this->Warnings).push_back(text);
}

std::string vtkShapeSimErrorObserver::GetFirstError() const
{
  return this->Errors.empty() ? std::string() : Stripped(this->Errors.front());
}

std::string vtkShapeSimErrorObserver::GetLastError() const
{
  return this->Errors.empty() ? std::string() : Stripped(this->Errors.back());
}

std::string vtkShapeSimErrorObserver::Stripped(const std::string& error)
{
  std::string text = error;
  // vtkErrorMacro text reads "ERROR: In <file>, line <n>\n<class> (<ptr>): <message>".
  const auto newline = text.rfind('\n');
  if (newline != std::string::npos)
  {
    text = text.substr(newline + 1);
  }
  const auto colon = text.find("): ");
  if (colon != std::string::npos)
  {
    text = text.substr(colon + 3);
  }
  return text;
}

void vtkShapeSimErrorObserver::Clear()
{
  this->Errors.clear();
  this->Warnings.clear();
}
