#include "LoadValidatedSurface.h"
#include "SharedReports.h"

#include <exception>
#include <system_error>
#include <thread>

namespace shapesim
{
namespace
{
// One surface read and validated, or the exception that stopped it, and how
// long it took (wall clock).
struct LoadAttempt
{
  LoadedSurface Loaded;
  std::exception_ptr Failure;
  double Seconds = 0.0;
  void Run(const std::string& path)
  {
    const auto start = Clock::now();
    try
    {
      this->Loaded = LoadValidatedSurface(path);
    }
    catch (...)
    {
      this->Failure = std::current_exception();
    }
    this->Seconds = SecondsSince(start);
  }
};
}

std::pair<LoadedSurface, LoadedSurface> LoadValidatedSurfaces(const std::string& fileA,
  const std::string& fileB,
  std::array<double, 2>& seconds)
{
  LoadAttempt a, b;
  std::thread reading;
  try
  {
    reading = std::thread([&b, &fileB] { b.Run(fileB); });
  }
  catch (const std::system_error&)
  {
    b.Run(fileB); // no second thread: one after the other
  }
  a.Run(fileA);
  if (reading.joinable())
  {
    reading.join();
  }
  for (const LoadAttempt* attempt : { &a, &b })
  {
    if (attempt->Failure)
    {
      std::rethrow_exception(attempt->Failure);
    }
  }
  seconds = { a.Seconds, b.Seconds };
  return { std::move(a.Loaded), std::move(b.Loaded) };
}
}
