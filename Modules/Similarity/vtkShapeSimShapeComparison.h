// The comparison of two closed surfaces after Novotni & Klein, as one filter:
// pose alignment of A onto B (vtkShapeSimPoseAlignment), both signed distance
// fields on one common grid in B's canonical frame (unit volume, so the
// histograms' d_max = cbrt(V) = 1), the distance histograms and the
// normalised volume error (vtkShapeSimDistanceHistogram), and deviation maps.
//
// Inputs: port 0 the moving surface A, port 1 the fixed surface B (closed,
// consistently oriented: e.g. from vtkShapeSimSurfaceLoader). A
// vtkPolyDataAlgorithm (its surfaces first) that does its work in RequestData.
// Outputs, all in B's input frame and units:
//  0  A aligned onto B, with point array "SignedDistance": each point's
//     exact signed distance to B's surface (negative inside B; distance and
//     sign as the exact distance field's, vtkShapeSimExactDistance);
//  1  B, with "SignedDistance" towards aligned A;
//     (without ComputeDeviationMaps, 0 and 1 carry no "SignedDistance")
//  2  the common grid (vtkImageData whose direction matrix carries B's
//     principal axes, so it overlays outputs 0 and 1 in ParaView) with
//     "SignedDistanceA", "SignedDistanceB" (float, B's units) and
//     "OccupancyA", "OccupancyB" (1 inside);
//  3  the histogram table of vtkShapeSimDistanceHistogram.
//
// The grid covers both canonical shapes with a margin of two voxels: only
// voxels inside A or B enter the histograms, and their distances to the other
// shape are exact (Exact backend) wherever they lie on the grid.
#ifndef vtkShapeSimShapeComparison_h
#define vtkShapeSimShapeComparison_h

#include "ShapeSimSimilarityModule.h"
#include "vtkNew.h"
#include "vtkPolyDataAlgorithm.h"

#include <string>
#include <utility>
#include <vector>

class vtkMatrix4x4;
class vtkTable;

class SHAPESIMSIMILARITY_EXPORT vtkShapeSimShapeComparison : public vtkPolyDataAlgorithm
{
public:
  static vtkShapeSimShapeComparison* New();
  vtkTypeMacro(vtkShapeSimShapeComparison, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  void SetMovingData(vtkDataObject* input) { this->SetInputDataObject(0, input); }
  void SetFixedData(vtkDataObject* input) { this->SetInputDataObject(1, input); }

  // Voxels along the longest side of the common grid of the distance fields.
  vtkSetClampMacro(Resolution, int, 8, 2048);
  vtkGetMacro(Resolution, int);
  // Voxels along the longest side of the occupancy grid of the pose search;
  // 0 means min(Resolution, 64).
  vtkSetClampMacro(AlignmentResolution, int, 0, 1024);
  vtkGetMacro(AlignmentResolution, int);
  vtkSetClampMacro(NumberOfBins, int, 1, 100000);
  vtkGetMacro(NumberOfBins, int);
  // vtkShapeSimSignedDistanceField::Exact or ZBuffer.
  vtkSetClampMacro(Backend, int, 0, 1);
  vtkGetMacro(Backend, int);
  // OpenGL backend for ZBuffer: "osmesa", "egl", "auto" or "".
  vtkSetStdStringFromCharMacro(RenderBackend);
  vtkGetCharFromStdStringMacro(RenderBackend);
  // ZBuffer: vtkShapeSimSignedDistanceField::PaperD3D or Euclidean (default:
  // its NVE is within 5 % of the exact backend's at resolution 128, D3D's 16 %
  // above; see Documentation/distance-fields.md), for both fields.
  vtkSetClampMacro(ZBufferPropagation, int, 0, 1);
  vtkGetMacro(ZBufferPropagation, int);
  vtkSetMacro(AllowReflection, bool);
  vtkGetMacro(AllowReflection, bool);
  vtkBooleanMacro(AllowReflection, bool);
  // The deviation maps of outputs 0 and 1 (point arrays "SignedDistance");
  // default on. Off, those outputs are the surfaces alone and the score
  // costs nothing more (shapesim compare computes them only for --out).
  vtkSetMacro(ComputeDeviationMaps, bool);
  vtkGetMacro(ComputeDeviationMaps, bool);
  vtkBooleanMacro(ComputeDeviationMaps, bool);
  // Passed to vtkShapeSimPoseAlignment (its defaults when negative).
  vtkSetMacro(SymmetryTolerance, double);
  vtkGetMacro(SymmetryTolerance, double);
  vtkSetMacro(SweepStep, double);
  vtkGetMacro(SweepStep, double);

  // Results of the last update.
  double GetNormalizedVolumeError() const { return this->Scores[0]; }
  double GetNormalizedVolumeErrorAB() const { return this->Scores[1]; }
  double GetNormalizedVolumeErrorBA() const { return this->Scores[2]; }
  // In units of d_max = cbrt(V_B) (the canonical frame).
  double GetMeanExteriorDistanceAB() const { return this->Scores[3]; }
  double GetMeanExteriorDistanceBA() const { return this->Scores[4]; }
  // A's input coordinates -> B's input coordinates (rotation, translation and
  // uniform scale).
  vtkMatrix4x4* GetMatrix() { return this->Matrix; }
  double GetScale() const { return this->Scale; }
  double GetSymmetricDifference() const { return this->SymmetricDifference; }
  const std::string& GetAlignmentCase() const { return this->AlignmentCase; }
  int GetNumberOfCandidates() const { return this->NumberOfCandidates; }
  bool GetReflected() const { return this->Reflected; }
  const std::vector<std::string>& GetWarnings() const { return this->Warnings; }
  const int* GetGridDimensions() const VTK_SIZEHINT(3) { return this->GridDimensions; }
  // (step, wall-clock seconds) of the last update, in pipeline order:
  // alignment (split into alignment_canonical_poses, _occupancies,
  // _candidates and _refinement), canonical_pose, distance_field_a,
  // distance_field_b, histograms, deviation_maps.
  const std::vector<std::pair<std::string, double>>& GetTimings() const { return this->Timings; }
  // The same as a table (emptied first): columns "step" (strings) and "seconds".
  void GetTimingsTable(vtkTable* table) const;

  // Any of the four outputs (a vtkPolyDataAlgorithm's GetOutput(port) would
  // give only the surfaces).
  vtkDataObject* GetOutput(int port) { return this->GetOutputDataObject(port); }

protected:
  vtkShapeSimShapeComparison();
  ~vtkShapeSimShapeComparison() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimShapeComparison(const vtkShapeSimShapeComparison&) = delete;
  void operator=(const vtkShapeSimShapeComparison&) = delete;

  int Resolution = 64;
  int AlignmentResolution = 0;
  int NumberOfBins = 200;
  int Backend = 0;
  std::string RenderBackend;
  int ZBufferPropagation = 1;
  bool AllowReflection = false;
  bool ComputeDeviationMaps = true;
  double SymmetryTolerance = -1.0;
  double SweepStep = -1.0;

  double Scores[5] = { 0, 0, 0, 0, 0 };
  vtkNew<vtkMatrix4x4> Matrix;
  double Scale = 1.0;
  double SymmetricDifference = 0.0;
  std::string AlignmentCase;
  int NumberOfCandidates = 0;
  bool Reflected = false;
  std::vector<std::string> Warnings;
  int GridDimensions[3] = { 0, 0, 0 };
  std::vector<std::pair<std::string, double>> Timings;
};

#endif
