// Uses an installed ShapeSim module from an outside project.
#include "vtkNew.h"
#include "vtkShapeSimErrorObserver.h"

#include <iostream>

int main()
{
  vtkNew<vtkShapeSimErrorObserver> observer;
  const char* text = "ERROR: In x.cxx, line 1\nvtkThing (0x0): a message\n\n";
  observer->Execute(nullptr, vtkCommand::ErrorEvent, const_cast<char*>(text));
  if (observer->GetFirstError() != "a message")
  {
    std::cerr << "unexpected: " << observer->GetFirstError() << std::endl;
    return 1;
  }
  std::cout << "ShapeSim found and linked" << std::endl;
  return 0;
}
