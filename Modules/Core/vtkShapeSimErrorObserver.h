// Collects the text of ErrorEvent/WarningEvent invocations on VTK objects so a
// program can print one clear message instead of VTK's multi-line log output.
// How a caller reads a ShapeSim failure (Documentation/README.md, "Errors"):
//
//   vtkNew<vtkShapeSimErrorObserver> errors;
//   errors->ObserveErrorsOf(reader);
//   reader->Update();
//   if (reader->GetErrorCode()) { std::cerr << errors->GetFirstError(); }
#ifndef vtkShapeSimErrorObserver_h
#define vtkShapeSimErrorObserver_h

#include "ShapeSimCoreModule.h"
#include "vtkCommand.h"

#include <string>
#include <vector>

class SHAPESIMCORE_EXPORT vtkShapeSimErrorObserver : public vtkCommand
{
public:
  static vtkShapeSimErrorObserver* New();
  vtkTypeMacro(vtkShapeSimErrorObserver, vtkCommand);

  // Observe errors and warnings of `object` with this observer. For an
  // algorithm also its executive, whose "returned failure for request" error
  // (when RequestData returns 0) repeats what the algorithm said: it is kept
  // off VTK's output window and not collected.
  void ObserveErrorsOf(vtkObject* object);

  void Execute(vtkObject* caller, unsigned long eventId, void* callData) override;

  bool HasErrors() const { return !this->Errors.empty(); }
  const std::vector<std::string>& GetErrors() const { return this->Errors; }
  const std::vector<std::string>& GetWarnings() const { return this->Warnings; }
  // The first error, stripped of VTK's "ERROR: In file, line N" prefix.
  std::string GetFirstError() const;
  // The last error, stripped the same way (what a class that forwards the
  // failure of an object it uses reads after that object's call failed).
  std::string GetLastError() const;
  void Clear();

protected:
  vtkShapeSimErrorObserver() = default;
  ~vtkShapeSimErrorObserver() override = default;

private:
  vtkShapeSimErrorObserver(const vtkShapeSimErrorObserver&) = delete;
  void operator=(const vtkShapeSimErrorObserver&) = delete;

  static std::string Stripped(const std::string& text);

  std::vector<std::string> Errors;
  std::vector<std::string> Warnings;
};

#endif
