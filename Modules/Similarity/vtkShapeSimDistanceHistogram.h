// Distance histograms of two shapes A and B sampled as signed distance fields
// on one grid (negative inside), and the normalised volume error of Novotni &
// Klein, section 5.
//
// For n bins of width eps = DMaximum / n over [0, DMaximum]:
//   h_A(j) = fraction of B's volume inside the offset hull of A at (j+1) eps,
//   h_B(j) = fraction of A's volume inside the offset hull of B at (j+1) eps,
// counted in one pass over the voxels (a voxel belongs to a shape when its
// signed distance is negative) and accumulated, as in the paper's §5.1. (The
// paper's listing names the two counters the other way round from its own
// definition; this follows the definition.) Voxels farther than DMaximum are
// in no hull, so h(n-1) < 1 when part of a volume lies farther out.
//
//   NVE    = sum_j (1 - h_A(j)) + (1 - h_B(j))       (the paper's Tables 1-3)
//   NVE_AB = sum_j (1 - h_B(j))    (A's volume outside B's hulls)
//   NVE_BA = sum_j (1 - h_A(j))    (B's volume outside A's hulls)
// NVE_AB equals n / DMaximum times the mean of min(d_B, DMaximum) over A's
// voxels outside B, less about half a bin per outside voxel (the bins count
// whole offsets); the untruncated mean exterior distances are reported too.
//
// Input port 0: A's field, port 1: B's field (vtkImageData with equal
// dimensions), arrays chosen with SetInputArrayToProcess (default
// "SignedDistance" point arrays). Output: a vtkTable with columns "offset"
// ((j+1) eps), "h_A", "h_B", "count_A", "count_B" (per-bin voxel counts before
// accumulation); the scores also go into its field data.
#ifndef vtkShapeSimDistanceHistogram_h
#define vtkShapeSimDistanceHistogram_h

#include "ShapeSimSimilarityModule.h"
#include "vtkTableAlgorithm.h"

#include <vector>

class SHAPESIMSIMILARITY_EXPORT vtkShapeSimDistanceHistogram : public vtkTableAlgorithm
{
public:
  static vtkShapeSimDistanceHistogram* New();
  vtkTypeMacro(vtkShapeSimDistanceHistogram, vtkTableAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  // Number of bins n (the paper uses 200).
  vtkSetClampMacro(NumberOfBins, int, 1, 1000000);
  vtkGetMacro(NumberOfBins, int);

  // Range of the histograms, d_max. The paper sets it to cbrt(V) of the
  // unit-volume shapes, i.e. 1. A value <= 0 means cbrt of the mean of the two
  // voxelised volumes.
  vtkSetMacro(DMaximum, double);
  vtkGetMacro(DMaximum, double);

  // Convenience: connect A's and B's fields.
  void SetFieldA(vtkDataObject* field) { this->SetInputData(0, field); }
  void SetFieldB(vtkDataObject* field) { this->SetInputData(1, field); }

  // Results of the last update.
  vtkGetMacro(NormalizedVolumeError, double);
  vtkGetMacro(NormalizedVolumeErrorAB, double);
  vtkGetMacro(NormalizedVolumeErrorBA, double);
  // Mean of max(0, d_B) over A's voxels, and of max(0, d_A) over B's voxels.
  vtkGetMacro(MeanExteriorDistanceAB, double);
  vtkGetMacro(MeanExteriorDistanceBA, double);
  // Voxels inside A, inside B, inside both.
  vtkGetMacro(VoxelsA, long long);
  vtkGetMacro(VoxelsB, long long);
  vtkGetMacro(VoxelsBoth, long long);
  // The d_max used (DMaximum or the derived value).
  vtkGetMacro(DMaximumUsed, double);
  const std::vector<double>& GetHistogramA() const { return this->HistogramA; }
  const std::vector<double>& GetHistogramB() const { return this->HistogramB; }

protected:
  vtkShapeSimDistanceHistogram();
  ~vtkShapeSimDistanceHistogram() override = default;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

private:
  vtkShapeSimDistanceHistogram(const vtkShapeSimDistanceHistogram&) = delete;
  void operator=(const vtkShapeSimDistanceHistogram&) = delete;

  int NumberOfBins = 200;
  double DMaximum = 1.0;

  double NormalizedVolumeError = 0.0;
  double NormalizedVolumeErrorAB = 0.0;
  double NormalizedVolumeErrorBA = 0.0;
  double MeanExteriorDistanceAB = 0.0;
  double MeanExteriorDistanceBA = 0.0;
  long long VoxelsA = 0;
  long long VoxelsB = 0;
  long long VoxelsBoth = 0;
  double DMaximumUsed = 0.0;
  std::vector<double> HistogramA;
  std::vector<double> HistogramB;
};

#endif
