#include "ShapeSimApp.h"

#include <iostream>

namespace shapesim
{
void AddCommonOptions(CLI::App* sub, CommonOptions& options)
{
  sub->add_flag("--json", options.Json, "Print one JSON object on stdout");
  sub->add_flag("-q,--quiet", options.Quiet, "No log lines on stderr");
}

void PrintJson(const nlohmann::json& object)
{
  // Non-finite numbers would make invalid JSON; nlohmann writes them as null.
  std::cout << object.dump(2) << std::endl;
}

void Log(const CommonOptions& options, const std::string& line)
{
  if (!options.Quiet)
  {
    std::cerr << "shapesim: " << line << std::endl;
  }
}
}
