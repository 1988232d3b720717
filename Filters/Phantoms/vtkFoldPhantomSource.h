/**
 * @class   vtkFoldPhantomSource
 * @brief   The paper's mathematical phantoms: a sheet of colon wall with half-sine haustral
 *          folds and hemispherical polyps.
 *
 * Produces a triangulated sheet x in [0, SheetLength], y in [0, SheetWidth] (mm; x is the
 * stretch axis, z points towards the lumen). Fold k is the ridge
 * z = h sin(pi (x - x0) / w) on x0 <= x <= x0 + w across the full sheet width, or across the
 * fraction Extent of it centred at CenterY with a raised-cosine taper one fold width long at
 * each end. A polyp is a sphere of radius r centred on the wall point above (cx, cy); the part
 * above the wall is kept. Every vertex lies on the analytic surface and the rim where a polyp
 * meets the wall is a line of the mesh. The geometry is computed by foldremoval::
 * GenerateFoldPhantom (Filters/Core/FoldPhantom.h).
 *
 * Output port 0 (vtkPolyData): the triangles (normals towards +z, the lumen) with point arrays
 * FeatureId (0 wall, 1..nf folds, nf+1.. polyps), FeatureType (0 wall, 1 fold, 2 polyp) and
 * Normals (analytic unit normals).
 * Output port 1 (vtkTable): one row per FeatureId (row 0 is the wall) with the columns
 * FeatureId, FeatureType, X_mm, Y_mm, Width_mm, Extent, Height_mm, Radius_mm and
 * CrestCurvature_per_mm: for a fold X is its crest line x0 + w/2, Width its w, Height its h,
 * CrestCurvature h pi^2 / w^2; for a polyp X, Y its centre, Width its diameter, Height and
 * Radius its r, CrestCurvature 1/r; Extent is the fraction of the sheet width covered.
 *
 * Preset selects the folds and polyps: Custom uses the Folds and Polyps given here; the
 * paper presets (Fig. 2a, Fig. 2d) and Partial Fold (Fig. 2d's fold over the middle third of
 * the width, Extent 1/3) use their own folds and polyps and ignore Folds and Polyps.
 * SheetLength, SheetWidth and MeshSpacing apply to every preset (the presets' features are
 * placed for the default 80 x 40 mm sheet).
 *
 * In a parallel run (pieces requested) each piece is a contiguous range of the sheet's
 * triangles with the points they use (points on a boundary between pieces are in both) and
 * their global ids (point array GlobalPointIds, the index in the whole sheet); the feature
 * table is in piece 0 only.
 *
 * @warning On bad parameters (non-positive sizes, a spacing coarser than a feature, features
 * outside the sheet or overlapping) the source reports an error and produces empty outputs.
 */
#ifndef vtkFoldPhantomSource_h
#define vtkFoldPhantomSource_h

#include "FoldRemovalFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include <vector> // for the fold and polyp lists

class FOLDREMOVALFILTERS_EXPORT vtkFoldPhantomSource : public vtkPolyDataAlgorithm
{
public:
  static vtkFoldPhantomSource* New();
  vtkTypeMacro(vtkFoldPhantomSource, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum PresetType
  {
    CUSTOM = 0,
    PAPER_FIG_2A = 1,
    PAPER_FIG_2D = 2,
    PARTIAL_FOLD = 3
  };

  ///@{
  /**
   * Which phantom to build: CUSTOM (the Folds and Polyps below), PAPER_FIG_2A (default: one
   * fold, a polyp on the flat wall and one on the fold's crest), PAPER_FIG_2D (one fold, a
   * polyp on the flat wall and one on the fold's side) or PARTIAL_FOLD (as PAPER_FIG_2D with
   * the fold over the middle third of the width, foldremoval::PartialFoldSpec).
   */
  vtkSetClampMacro(Preset, int, CUSTOM, PARTIAL_FOLD);
  vtkGetMacro(Preset, int);
  ///@}

  ///@{
  /**
   * Size of the sheet in x (the stretch axis) and y, in mm. Defaults 80 and 40.
   */
  vtkSetMacro(SheetLength, double);
  vtkGetMacro(SheetLength, double);
  vtkSetMacro(SheetWidth, double);
  vtkGetMacro(SheetWidth, double);
  ///@}

  ///@{
  /**
   * Target edge length of the mesh in mm. Default 0.4, so an 8 mm polyp spans 20 edges.
   */
  vtkSetMacro(MeshSpacing, double);
  vtkGetMacro(MeshSpacing, double);
  ///@}

  ///@{
  /**
   * The folds of the Custom preset, 5 numbers each (mm, except extent): position x0, width w,
   * height h, extent (fraction of the sheet width in (0, 1]) and centre in y (< 0: the sheet's
   * centre). SetNumberOfFolds resizes the list (new folds are zero: set them), SetFold sets
   * one, AddFold appends one. Default: one full-width fold 40 20 5 1 -1 (as Fig. 2a).
   */
  void SetNumberOfFolds(int count);
  int GetNumberOfFolds() const;
  void SetFold(
    int index, double position, double width, double height, double extent, double centerY);
  void AddFold(double position, double width, double height, double extent, double centerY);
  void RemoveAllFolds();
  ///@}

  ///@{
  /**
   * The polyps of the Custom preset, 3 numbers each (mm): centre x, centre y, radius.
   * Default: 20 20 4 and 50 20 4 (as Fig. 2a).
   */
  void SetNumberOfPolyps(int count);
  int GetNumberOfPolyps() const;
  void SetPolyp(int index, double centerX, double centerY, double radius);
  void AddPolyp(double centerX, double centerY, double radius);
  void RemoveAllPolyps();
  ///@}

protected:
  vtkFoldPhantomSource();
  ~vtkFoldPhantomSource() override = default;

  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Preset = PAPER_FIG_2A;
  double SheetLength = 80.0;
  double SheetWidth = 40.0;
  double MeshSpacing = 0.4;
  std::vector<double> Folds;  // 5 per fold
  std::vector<double> Polyps; // 3 per polyp

private:
  vtkFoldPhantomSource(const vtkFoldPhantomSource&) = delete;
  void operator=(const vtkFoldPhantomSource&) = delete;
};

#endif
