// Renders an all-pairs score matrix (normalised volume error: 0 on the
// diagonal, larger = less similar) as a heat map, off-screen, into an RGB
// image: one nearest-neighbour image cell per pair on a perceptual (viridis)
// colour map, a colour bar, row and column names, and optionally the shapes'
// groups (rows and columns ordered by group, separated by thin lines, group
// ids beside the rows) and classes (a coloured strip beside the rows and
// columns with a legend).
//
// Input port 0: a vtkTable of n numeric columns (the candidates) and n rows
// (the queries); row i, column j is the score of query i against candidate j.
// NaN cells are drawn grey. Output: Width x Height RGB pixels.
#ifndef vtkShapeSimMatrixHeatMap_h
#define vtkShapeSimMatrixHeatMap_h

#include "ShapeSimVisualizationModule.h"
#include "vtkShapeSimPictureAlgorithm.h"

#include <vector>

class vtkIntArray;
class vtkLookupTable;
class vtkStringArray;

class SHAPESIMVISUALIZATION_EXPORT vtkShapeSimMatrixHeatMap : public vtkShapeSimPictureAlgorithm
{
public:
  static vtkShapeSimMatrixHeatMap* New();
  vtkTypeMacro(vtkShapeSimMatrixHeatMap, vtkShapeSimPictureAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkSetStringMacro(Title);
  vtkGetStringMacro(Title);

  // One name per shape, for rows and columns alike (default: the table's
  // column names). The directory prefix and the ending (from a '.', '_', '-'
  // or ' ', e.g. ".ply") shared by all names are dropped, and names longer
  // than MaximumLabelLength characters are shortened in the middle. Drawn
  // only when n <= MaximumLabelledShapes.
  void SetNames(vtkStringArray* names);
  vtkGetObjectMacro(Names, vtkStringArray);
  // Names for SetNames from file paths, as `shapesim matrix` draws them: each
  // path's folder and stem ("bones/femur_l" for "data/bones/femur_l.ply";
  // `names` emptied first).
  static void FolderAndStemNames(vtkStringArray* paths, vtkStringArray* names);
  vtkSetClampMacro(MaximumLabelledShapes, int, 0, 1000);
  vtkGetMacro(MaximumLabelledShapes, int);
  vtkSetClampMacro(MaximumLabelLength, int, 8, 200);
  vtkGetMacro(MaximumLabelLength, int);

  // Optional group id per shape: rows and columns are drawn ordered by group
  // id, then in their original order, with white lines between groups and
  // the ids beside the rows (left out for groups too small to hold theirs).
  void SetGroups(vtkIntArray* groups);
  vtkGetObjectMacro(Groups, vtkIntArray);

  // Optional class name per shape, drawn as a coloured strip with a legend.
  void SetClassLabels(vtkStringArray* classes);
  vtkGetObjectMacro(ClassLabels, vtkStringArray);

  // Scores mapped onto the colour map; values above the range take its top
  // colour. When the maximum is not above the minimum (the default), the
  // range is [0, 95th percentile of the finite off-diagonal scores], so a few
  // very dissimilar pairs do not wash the picture out.
  vtkSetVector2Macro(ColourRange, double);
  vtkGetVector2Macro(ColourRange, double);

  // After an update: the range that was used, and the lookup table that
  // coloured the cells (for callers and tests that read colours back).
  void GetAppliedColourRange(double range[2]) const;
  vtkLookupTable* GetLookupTable();

  // After an update: the pixel rectangle of the cells in the output image
  // (x0, x1, y0, y1, in output pixel coordinates with y up; the cells span
  // [x0, x1) x [y0, y1)), and the row/column drawn at display position k,
  // counted from the top row and the left column.
  void GetMatrixRectangle(double rectangle[4]) const;
  const std::vector<int>& GetDisplayOrder() const { return this->DisplayOrder; }

protected:
  vtkShapeSimMatrixHeatMap();
  ~vtkShapeSimMatrixHeatMap() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimMatrixHeatMap(const vtkShapeSimMatrixHeatMap&) = delete;
  void operator=(const vtkShapeSimMatrixHeatMap&) = delete;

  // Reports a bad input (error code BadInput) and returns 0.
  int Reject(const std::string& defect);

  char* Title = nullptr;
  vtkStringArray* Names = nullptr;
  vtkIntArray* Groups = nullptr;
  vtkStringArray* ClassLabels = nullptr;
  int MaximumLabelledShapes = 80;
  int MaximumLabelLength = 32;
  double ColourRange[2] = { 0.0, 0.0 };

  double AppliedColourRange[2] = { 0.0, 1.0 };
  double MatrixRectangle[4] = { 0.0, 0.0, 0.0, 0.0 };
  std::vector<int> DisplayOrder;
  vtkSmartPointer<vtkLookupTable> LookupTable;
};

#endif
