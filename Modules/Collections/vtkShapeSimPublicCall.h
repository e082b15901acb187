// The failure bookkeeping of the index handles (vtkShapeSimShapeIndex,
// vtkShapeSimShardedIndex): each public call that can fail holds one; the
// outermost clears the handle's last failure and code and, returning, raises
// the failure it recorded as the handle's one VTK error (messages are
// composed on the way out, e.g. "cannot create the index: " + the SQLite
// error, so they cannot be raised where they start). Private to the module.
#ifndef vtkShapeSimPublicCall_h
#define vtkShapeSimPublicCall_h

#include "vtkErrorCode.h"

#include <functional>
#include <string>
#include <utility>

class vtkShapeSimPublicCall
{
public:
  vtkShapeSimPublicCall(
    int& calls, std::string& failure, unsigned long& code, std::function<void()> raise)
    : Calls(calls)
    , Failure(failure)
    , Raise(std::move(raise))
    , Outermost(calls++ == 0)
  {
    if (this->Outermost)
    {
      failure.clear();
      code = vtkErrorCode::NoError;
    }
  }
  ~vtkShapeSimPublicCall()
  {
    if (--this->Calls == 0 && this->Outermost && !this->Failure.empty())
    {
      this->Raise();
    }
  }
  vtkShapeSimPublicCall(const vtkShapeSimPublicCall&) = delete;
  vtkShapeSimPublicCall& operator=(const vtkShapeSimPublicCall&) = delete;

private:
  int& Calls;
  const std::string& Failure;
  std::function<void()> Raise;
  bool Outermost;
};

#endif
