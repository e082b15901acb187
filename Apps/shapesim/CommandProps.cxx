// shapesim props MESH [--json]: volume, area and the validation report of one
// surface. The JSON is built by PropsJson() from the validated surface, so
// mass properties (centroid, inertia, principal axes) are one more block there.
#include "LoadValidatedSurface.h"
#include "MassPropertiesJson.h"
#include "ShapeSimApp.h"
#include "SharedReports.h"

#include <iostream>
#include <memory>
#include <sstream>

namespace shapesim
{
namespace
{
nlohmann::json ReportJson(const vtkShapeSimSurfaceReport& report)
{
  nlohmann::json json;
  json["watertight"] = report.Watertight;
  json["reoriented"] = report.Reoriented;
  json["inside_outside"] =
    report.InsideOutsideByWindingNumber ? "winding_number" : "closed_surface";
  json["components"] = nlohmann::json::array();
  for (const auto& c : report.Components)
  {
    json["components"].push_back({ { "faces", c.Faces },
      { "volume", c.Volume },
      { "volume_share", c.VolumeShare },
      { "area", c.Area },
      { "cavity", c.Cavity } });
  }
  json["defects"] = nlohmann::json::array();
  for (const auto& d : report.Defects)
  {
    json["defects"].push_back({ { "kind", d.Kind }, { "count", d.Count }, { "action", d.Action } });
  }
  return json;
}

// Everything props reports about a validated surface.
nlohmann::json PropsJson(const LoadedSurface& loaded)
{
  nlohmann::json json;
  json["file"] = loaded.File;
  json["format"] = loaded.Format;
  json["points"] = loaded.Surface->GetNumberOfPoints();
  json["faces"] = loaded.Surface->GetNumberOfPolys();
  json["volume"] = loaded.Report.Volume;
  json["area"] = loaded.Report.Area;
  json.update(ReportJson(loaded.Report));
  json.update(MassPropertiesJson(loaded.File, loaded.Surface));
  return json;
}

void PrintSummary(const LoadedSurface& loaded)
{
  const auto& r = loaded.Report;
  std::cout << loaded.File << " (" << loaded.Format << ")\n"
            << "  points " << loaded.Surface->GetNumberOfPoints() << ", faces "
            << loaded.Surface->GetNumberOfPolys() << "\n"
            << "  volume " << r.Volume << ", area " << r.Area << "\n"
            << "  watertight as read: " << (r.Watertight ? "yes" : "no")
            << ", reoriented: " << (r.Reoriented ? "yes" : "no") << ", components "
            << r.Components.size() << "\n";
  if (r.InsideOutsideByWindingNumber)
  {
    std::cout << "  inside/outside by winding number (not certified closed)\n";
  }
  for (const auto& d : r.Defects)
  {
    std::cout << "  defect " << d.Kind << " x" << d.Count << ": " << d.Action << "\n";
  }
}
}

Command RegisterPropsCommand(CLI::App& app)
{
  struct Options
  {
    CommonOptions Common;
    std::string Mesh;
  };
  auto options = std::make_shared<Options>();
  Command command;
  command.Sub = app.add_subcommand(
    "props", "Volume, area and validation report (watertight, components, defects) of a mesh");
  command.Sub
    ->add_option(
      "MESH", options->Mesh, "Surface mesh: .stl (ascii/binary), .ply, .obj, .off, .vtp, .vtk")
    ->required();
  AddCommonOptions(command.Sub, options->Common);
  AddStrictOption(command.Sub);
  command.Run = [options]()
  {
    const LoadedSurface loaded = LoadValidatedSurface(options->Mesh);
    LogDefects(options->Common, loaded);
    if (options->Common.Json)
    {
      PrintJson(PropsJson(loaded));
    }
    else
    {
      PrintSummary(loaded);
    }
    return static_cast<int>(ExitCode::Success);
  };
  return command;
}
}
