// Renders a query surface and its search results as a contact sheet, off-screen,
// into an RGB image: a grid of tiles (columns chosen to make the tiles as large
// as the picture's aspect allows), each surface shaded in its own tile with a
// caption under it, the query first, framed and tinted.
//
// Input port 0 (repeatable, AddInputData / AddInputConnection): the surfaces,
// the query first, then the results in rank order, all in one frame. Every
// tile looks along the same ViewDirection with the same ViewUp (so the shapes
// are seen in the same orientation), each zoomed to its own extent.
#ifndef vtkShapeSimContactSheet_h
#define vtkShapeSimContactSheet_h

#include "ShapeSimVisualizationModule.h"
#include "vtkShapeSimPictureAlgorithm.h"

#include <array>
#include <string>
#include <vector>

class vtkPolyData;
class vtkShapeSimSurfaceLoader;
class vtkStringArray;
class vtkTable;

class SHAPESIMVISUALIZATION_EXPORT vtkShapeSimContactSheet : public vtkShapeSimPictureAlgorithm
{
public:
  static vtkShapeSimContactSheet* New();
  vtkTypeMacro(vtkShapeSimContactSheet, vtkShapeSimPictureAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Caption under input i ('\n' separates lines); long lines are shortened in
  // the middle to fit their tile. Inputs without a caption get "query" or
  // their rank ("3.").
  void SetCaption(int i, const char* caption);
  const char* GetCaption(int i) const;
  // Replaces all captions, value i for input i.
  void SetCaptions(vtkStringArray* captions);
  void RemoveAllCaptions();

  // The captions the search command writes: "query: NAME" and
  // "RANK. NAME\nNVE 3.27".
  static std::string QueryCaption(const std::string& name);
  static std::string ResultCaption(int rank, const std::string& name, double nve);

  // The sheet of a search (shapesim search --out): replaces the inputs and
  // captions by `query` (in the query's frame, captioned "query: NAME" by the
  // file name of `queryPath`) and, in rank order, each row of `results`
  // (vtkShapeSimIndexSearch's output: columns path, nve, transform) as that
  // file's surface read and validated by `loader` (its validator's settings)
  // and moved into the query's frame by the inverse of the row's transform
  // (so scaled to the query), captioned "RANK. FOLDER/NAME\nNVE x". A result
  // whose file cannot be used is left out of the sheet: its path appended to
  // `leftOut` and "PATH: DEFECT" to `reasons`. Returns the number of results
  // drawn.
  int SetSearchResults(vtkPolyData* query,
    const char* queryPath,
    vtkTable* results,
    vtkShapeSimSurfaceLoader* loader,
    vtkStringArray* leftOut,
    vtkStringArray* reasons);

  // Optional line above the grid.
  vtkSetStringMacro(Title);
  vtkGetStringMacro(Title);

  // Direction the camera looks along and the world direction drawn upwards
  // (default: down -y with z up). Degenerate pairs fall back to a perpendicular up.
  vtkSetVector3Macro(ViewDirection, double);
  vtkGetVector3Macro(ViewDirection, double);
  vtkSetVector3Macro(ViewUp, double);
  vtkGetVector3Macro(ViewUp, double);

  // Surface colour of the results and of the query.
  vtkSetVector3Macro(SurfaceColour, double);
  vtkGetVector3Macro(SurfaceColour, double);
  vtkSetVector3Macro(QueryColour, double);
  vtkGetVector3Macro(QueryColour, double);

  // After an update: the number of grid columns and rows, and the pixel
  // rectangle (x0, x1, y0, y1, y up; covering [x0, x1) x [y0, y1)) of tile i,
  // and of the part of it where the surface is drawn (above the caption).
  int GetNumberOfColumns() const { return this->Columns; }
  int GetNumberOfRows() const { return this->Rows; }
  bool GetTileRectangle(int i, double rectangle[4]) const;
  bool GetSurfaceRectangle(int i, double rectangle[4]) const;

protected:
  vtkShapeSimContactSheet();
  ~vtkShapeSimContactSheet() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimContactSheet(const vtkShapeSimContactSheet&) = delete;
  void operator=(const vtkShapeSimContactSheet&) = delete;

  int Reject(const std::string& defect);

  std::vector<std::string> Captions;
  char* Title = nullptr;
  double ViewDirection[3] = { 0.0, -1.0, 0.0 };
  double ViewUp[3] = { 0.0, 0.0, 1.0 };
  double SurfaceColour[3] = { 0.89, 0.85, 0.76 };
  double QueryColour[3] = { 0.62, 0.76, 0.92 };

  int Columns = 0;
  int Rows = 0;
  std::vector<std::array<double, 4>> Tiles;
  std::vector<std::array<double, 4>> SurfaceAreas;
};

#endif
