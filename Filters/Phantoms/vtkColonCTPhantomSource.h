/**
 * @class   vtkColonCTPhantomSource
 * @brief   A synthetic CT colonography volume (HU) of a curved colon segment with haustral
 *          folds and polyps, with its true centerline and a table of the features.
 *
 * The colon runs along a smooth 3-D path (straight, S-curve or a sharp bend of radius twice
 * the lumen radius) through a body of soft tissue (an elliptic cylinder; air outside it in
 * the volume's corners) and leaves the volume through two faces. Its wall has radius
 * R(s, phi) = R0 - sum of folds (ridges along the arc length s, full rings or partial arcs of
 * a third of the circumference; FoldProfile chooses their shape across the width: a raised
 * cosine, smooth where it meets the wall, or a half-sine, which meets it at an angle); polyps
 * are balls centred on the wall, on the wall between folds, on a fold's crest and on a fold's
 * side. The image is
 * HU = tissue + (air - tissue) Phi(-d / BlurSigma) + Gaussian noise (d the signed distance to
 * the wall, tissue positive), so (air + tissue) / 2 lies exactly on the analytic wall. The
 * geometry and the image come from foldremoval::ColonPhantom (Filters/Core/ColonPhantom.h).
 *
 * Output port 0 (vtkImageData, spacing and origin in mm): point scalars "HU" (float) and the
 * labels FeatureId (int; 0 wall, 1..nf folds, nf+1.. polyps) and FeatureType (int; 0 wall,
 * 1 fold, 2 polyp). Labels are set within LabelBand of the wall on both sides (fold ids by
 * the voxel's position along and around the centerline, polyp ids within a polyp's radius
 * plus one voxel); a surface extracted from the volume gets them by probing the nearest voxel
 * (e.g. vtkProbeFilter with a vtkPointLocator-based strategy, or a nearest-voxel lookup), not
 * by interpolation, which would give fractional ids.
 * Output port 1 (vtkPolyData): the true centerline from face to face as one polyline sampled
 * every CenterlineStep mm, with point arrays ArcLength (mm, 0 where it enters the volume),
 * Radius (mm, distance to the nearest wall point, polyps included) and the rotation-minimizing
 * frame Tangent, Normal, Binormal (angles around the centerline are measured from Normal
 * towards Binormal).
 * Output port 2 (vtkTable): one row per FeatureId (row 0 the wall) with FeatureId,
 * FeatureType, Placement (polyps: 0 wall, 1 fold crest, 2 fold side; -1 otherwise),
 * HostFeatureId (the fold a polyp sits on, 0 the wall; -1 otherwise), ArcLength_mm, Angle_rad,
 * Width_mm (fold width along s, polyp diameter), Height_mm (fold height, polyp radius),
 * AngularExtent (fraction of the circumference), Radius_mm (polyps), CenterX_mm, CenterY_mm,
 * CenterZ_mm (polyp centre; fold crest point at its angular centre) and Description.
 *
 * Preset: TEST (default, 80 x 80 x 100 voxels of 0.8 x 0.8 x 1.0 mm), BENCHMARK (512 x 512 x
 * 400 voxels of 0.7 x 0.7 x 1.0 mm, 16 folds, 12 polyps), SHARP_BEND (128 x 64 x 112 voxels,
 * bend radius 22 mm = 2 x R0), CUSTOM and PARTIAL_FOLDS (TEST's volume with folds 2 to 4
 * partial, a third of the circumference at 0, -90 and -150 degrees, and fold 1 a full ring;
 * polyps on the wall, on fold 3's crest and on fold 4's side; appended after CUSTOM so that
 * saved states keep their numbers), REALISTIC (TEST's geometry 120 voxels long with tagged fluid
 * of 700 HU below a horizontal air-fluid level, gravity along +y, the patient's posterior; a
 * collapsed segment between folds 3 and 4 that splits the lumen's air in two; a small-bowel
 * loop of air 4 mm outside the wall; a rectal catheter, a plastic tube with air inside, from the
 * entry face to s = 25 mm) and REALISTIC_BENCHMARK (BENCHMARK's volume and features with the
 * same four), WHOLE_COLON (about 1.5 m of colon in 512 x 512 x 600 voxels of 0.7 x 0.7 x 1.0 mm:
 * rectum, sigmoid loop, descending colon, splenic flexure, transverse colon, hepatic flexure,
 * ascending colon and caecum, the flexures sharp bends of 32 mm radius; lumen radius 12 mm
 * (sigmoid) to 22 mm (caecum); 66 folds, 44 of them partial; 13 polyps). The realistic presets put
 * their analytic truth in the field data of the volume and of the table: TaggedFluidHU,
 * TaggedFluidGravity, TaggedFluidLevel_mm (fluid where gravity . x > level), CollapseArcLength_mm,
 * CollapseWidth_mm, CollapseDepth_mm, CollapseClosedInterval_mm, SmallBowelStart_mm,
 * SmallBowelEnd_mm, SmallBowelRadius_mm, CatheterTipArcLength_mm, CatheterRadii_mm (inner, outer)
 * and CatheterHU. The geometry properties (Dimensions, Spacing, Origin, PathShape, LumenRadius) and
 * the feature layout (NumberOfFolds, FoldHeight, FoldWidth, PartialFolds, PolypRadius) apply only
 * to CUSTOM; the fold profile and the image properties (noise, blur, seed, HU values, label band)
 * apply to every preset.
 *
 * In a parallel run each process makes only its part of the volume (the requested
 * sub-extent, from the whole z-slices it spans; every voxel as in the serial volume, see
 * foldremoval::ColonPhantom::GenerateSlices); the centerline and the table are on the first
 * process (piece 0) only.
 *
 * @warning Nonsensical properties (zero or negative dimensions or spacing, a lumen too wide
 * for the volume, a polyp radius <= 0, a fold as high as the lumen radius, too many voxels)
 * give an error naming the problem and its fix, and empty outputs.
 *
 * @sa vtkFoldPhantomSource
 */
#ifndef vtkColonCTPhantomSource_h
#define vtkColonCTPhantomSource_h

#include "FoldRemovalFiltersModule.h" // for export macro
#include "vtkImageAlgorithm.h"

class FOLDREMOVALFILTERS_EXPORT vtkColonCTPhantomSource : public vtkImageAlgorithm
{
public:
  static vtkColonCTPhantomSource* New();
  vtkTypeMacro(vtkColonCTPhantomSource, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum PresetType
  {
    TEST = 0,
    BENCHMARK = 1,
    SHARP_BEND = 2,
    CUSTOM = 3,
    PARTIAL_FOLDS = 4,
    REALISTIC = 5,
    REALISTIC_BENCHMARK = 6,
    WHOLE_COLON = 7
  };

  enum PathShapeType
  {
    STRAIGHT = 0,
    S_CURVE = 1,
    SHARP_BEND_PATH = 2,
    WHOLE_COLON_PATH = 3
  };

  enum FoldProfileType
  {
    RAISED_COSINE = 0,
    HALF_SINE = 1
  };

  ///@{
  /**
   * Which phantom to build (see the class description). Default TEST.
   */
  vtkSetClampMacro(Preset, int, TEST, WHOLE_COLON);
  vtkGetMacro(Preset, int);
  ///@}

  ///@{
  /**
   * CUSTOM geometry: the number of voxels per axis (default 80 80 100), the voxel spacing in
   * mm (default 0.8 0.8 1.0) and the position of voxel (0, 0, 0) in mm (default 0 0 0).
   */
  vtkSetVector3Macro(Dimensions, int);
  vtkGetVector3Macro(Dimensions, int);
  vtkSetVector3Macro(Spacing, double);
  vtkGetVector3Macro(Spacing, double);
  vtkSetVector3Macro(Origin, double);
  vtkGetVector3Macro(Origin, double);
  ///@}

  ///@{
  /**
   * CUSTOM geometry: the path of the centerline (STRAIGHT, S_CURVE (default), SHARP_BEND_PATH
   * or WHOLE_COLON_PATH) and the lumen radius R0 between folds in mm (default 11).
   */
  vtkSetClampMacro(PathShape, int, STRAIGHT, WHOLE_COLON_PATH);
  vtkGetMacro(PathShape, int);
  vtkSetMacro(LumenRadius, double);
  vtkGetMacro(LumenRadius, double);
  ///@}

  ///@{
  /**
   * CUSTOM features: NumberOfFolds folds (default 4) spaced evenly along the colon, each
   * FoldWidth mm wide along the centerline (default 8) and FoldHeight mm high (default 4);
   * with PartialFolds (default on) every third fold (the 2nd, 5th, ...) spans a third of the
   * circumference. Polyps of PolypRadius mm (default 4; 0 for none) sit on the wall between
   * folds, on a fold's crest and on a fold's side.
   */
  vtkSetMacro(NumberOfFolds, int);
  vtkGetMacro(NumberOfFolds, int);
  vtkSetMacro(FoldHeight, double);
  vtkGetMacro(FoldHeight, double);
  vtkSetMacro(FoldWidth, double);
  vtkGetMacro(FoldWidth, double);
  vtkSetMacro(PartialFolds, vtkTypeBool);
  vtkGetMacro(PartialFolds, vtkTypeBool);
  vtkBooleanMacro(PartialFolds, vtkTypeBool);
  vtkSetMacro(PolypRadius, double);
  vtkGetMacro(PolypRadius, double);
  ///@}

  ///@{
  /**
   * Every preset: the shape of the folds across their width w (height h, crest at the
   * middle). RAISED_COSINE: h (1 - cos(2 pi (s - s0) / w)) / 2 from the base s0,
   * smooth (zero slope) where it meets the wall, as real haustral folds are; h / 2 high at a
   * quarter of the width. HALF_SINE (default, the paper's fold): h sin(pi (s - s0) / w), meeting
   * the wall at an angle (slope pi h / w), like the Fold Phantom's folds; h / sqrt(2) high at a
   * quarter of the width. The voxel grid rounds off what is sharper than a voxel (the half-sine's
   * kinks, the raised cosine's crest, twice as curved as the half-sine's, and the creases around
   * polyps): on the noise-free TEST preset, vtkColonLumenSurface (defaults) lies within
   * 0.26 mm of the analytic wall with raised-cosine folds and 0.24 mm with half-sine folds.
   * The folds' nominal geometry (feature table) is the same for both; a polyp on a fold's
   * side sits on the flank, lower on the raised cosine.
   */
  vtkSetClampMacro(FoldProfile, int, RAISED_COSINE, HALF_SINE);
  vtkGetMacro(FoldProfile, int);
  ///@}

  ///@{
  /**
   * CT noise: standard deviation in HU (default 25) and the seed of the generator (default 1;
   * the same seed gives the identical volume).
   */
  vtkSetMacro(NoiseSigma, double);
  vtkGetMacro(NoiseSigma, double);
  vtkSetMacro(RandomSeed, int);
  vtkGetMacro(RandomSeed, int);
  ///@}

  ///@{
  /**
   * Partial-volume blur: standard deviation in mm of the Gaussian edge profile (default 0.6;
   * 0 gives a sharp edge).
   */
  vtkSetMacro(BlurSigma, double);
  vtkGetMacro(BlurSigma, double);
  ///@}

  ///@{
  /**
   * HU of the insufflated lumen (default -1000), of the wall and soft tissue (default 40) and
   * of the air outside the body (default -1000).
   */
  vtkSetMacro(LumenAirHU, double);
  vtkGetMacro(LumenAirHU, double);
  vtkSetMacro(TissueHU, double);
  vtkGetMacro(TissueHU, double);
  vtkSetMacro(OutsideAirHU, double);
  vtkGetMacro(OutsideAirHU, double);
  ///@}

  ///@{
  /**
   * How far from the wall, on either side, voxels carry fold labels, in mm (default 3), and
   * the sample spacing of the true centerline in mm (default 0.5).
   */
  vtkSetMacro(LabelBand, double);
  vtkGetMacro(LabelBand, double);
  vtkSetMacro(CenterlineStep, double);
  vtkGetMacro(CenterlineStep, double);
  ///@}

protected:
  vtkColonCTPhantomSource();
  ~vtkColonCTPhantomSource() override = default;

  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int Preset = TEST;
  int Dimensions[3] = { 80, 80, 100 };
  double Spacing[3] = { 0.8, 0.8, 1.0 };
  double Origin[3] = { 0.0, 0.0, 0.0 };
  int PathShape = S_CURVE;
  double LumenRadius = 11.0;
  int NumberOfFolds = 4;
  double FoldHeight = 4.0;
  double FoldWidth = 8.0;
  vtkTypeBool PartialFolds = 1;
  double PolypRadius = 4.0;
  int FoldProfile = HALF_SINE;
  double NoiseSigma = 25.0;
  int RandomSeed = 1;
  double BlurSigma = 0.6;
  double LumenAirHU = -1000.0;
  double TissueHU = 40.0;
  double OutsideAirHU = -1000.0;
  double LabelBand = 3.0;
  double CenterlineStep = 0.5;

private:
  vtkColonCTPhantomSource(const vtkColonCTPhantomSource&) = delete;
  void operator=(const vtkColonCTPhantomSource&) = delete;
};

#endif
