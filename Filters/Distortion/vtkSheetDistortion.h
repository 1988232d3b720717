/**
 * @class   vtkSheetDistortion
 * @brief   How much a flattened or stretched sheet distorts the 3-D lumen surface it was made
 *          from: per-triangle and per-point area ratio and angle distortion, and their summary.
 *
 * Input: a triangulated sheet with the point array OriginalCoordinates (three components,
 * each point's position on the 3-D surface, mm), as Colon Flatten writes it and Quasistatic
 * Stretch keeps it. The map from each 3-D triangle (its corners' OriginalCoordinates) to the
 * sheet triangle is affine; foldremoval::ComputeSheetDistortion (Filters/Core/Distortion/
 * SheetDistortion.h) measures it in the two triangles' own planes. For a stretched sheet the
 * reference is the same 3-D surface, so the values are those of flatten and stretch together.
 *
 * Output: the input (points, cells, every array) with
 * - cell arrays AreaRatio (sheet area / 3-D area), AngleDistortion (ratio of the map's
 *   singular values, >= 1), ConformalEnergy ((s1/s2 + s2/s1) / 2, the MIPS energy) and
 *   DegenerateTriangle (1 where the 3-D triangle has no area; its values are its corners'
 *   averages);
 * - point arrays AreaRatio and AngleDistortion, each point's 3-D-area-weighted mean over its
 *   triangles;
 * - field data (one value each): AreaRatio<S> and AngleDistortion<S> for S = Minimum,
 *   Percentile5, Median, Percentile95, Maximum, Mean (quantiles and mean weighted by 3-D
 *   area: the fraction of the colon wall), AreaRatioOutsideFraction (fraction of the 3-D area
 *   whose area ratio lies outside [LowerAreaRatio, UpperAreaRatio]),
 *   AngleDistortionAboveFraction (above UpperAngleDistortion), DistortionSurfaceArea and
 *   DistortionSheetArea (mm^2), DistortionDegenerateTriangles, DistortionCollapsedTriangles
 *   (zero area on the sheet) and the bounds used.
 *
 * Vertex and line cells are ignored. Progress 0 to 1; a parallel run measures the gathered
 * sheet on the first process (the others' outputs are empty).
 *
 * @warning Errors (vtkErrorMacro naming the problem and the fix, empty output): no input or
 * an empty one, no OriginalCoordinates point array (or not three components), polygons that
 * are not triangles or triangle strips, non-finite coordinates, every triangle degenerate.
 *
 * @sa vtkColonFlatten vtkQuasistaticStretch vtkWallIntensity
 */
#ifndef vtkSheetDistortion_h
#define vtkSheetDistortion_h

#include "FoldRemovalFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class FOLDREMOVALFILTERS_EXPORT vtkSheetDistortion : public vtkPolyDataAlgorithm
{
public:
  static vtkSheetDistortion* New();
  vtkTypeMacro(vtkSheetDistortion, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * The range of area ratios counted as faithful (defaults 0.8 and 1.25: at most a quarter
   * more or a fifth less area) and the largest faithful angle distortion (default 1.25);
   * the fractions of the 3-D area outside them are written to the field data.
   */
  vtkSetMacro(LowerAreaRatio, double);
  vtkGetMacro(LowerAreaRatio, double);
  vtkSetMacro(UpperAreaRatio, double);
  vtkGetMacro(UpperAreaRatio, double);
  vtkSetMacro(UpperAngleDistortion, double);
  vtkGetMacro(UpperAngleDistortion, double);
  ///@}

protected:
  vtkSheetDistortion() = default;
  ~vtkSheetDistortion() override = default;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double LowerAreaRatio = 0.8;
  double UpperAreaRatio = 1.25;
  double UpperAngleDistortion = 1.25;

private:
  vtkSheetDistortion(const vtkSheetDistortion&) = delete;
  void operator=(const vtkSheetDistortion&) = delete;
};

#endif
