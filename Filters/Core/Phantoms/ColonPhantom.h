/**
 * @file ColonPhantom.h
 * @brief A synthetic CT colonography volume (Hounsfield units) of a curved colon segment with
 * haustral folds and sessile polyps, its analytic wall, true centerline and labels. VTK-free.
 *
 * Geometry (mm, world coordinates of the voxel grid: x = Origin + index * Spacing):
 * - The true centerline c(s) is a smooth 3-D path (Straight, SCurve, SharpBend or
 *   WholeColon, placed relative to the volume's box) that enters the volume through one face
 *   and leaves it through one (WholeColon: the same); s is its arc length, 0 where it enters.
 *   A rotation-minimizing frame (T, N, B) is carried along it.
 * - A point x has tube coordinates (s, phi, rho): c(s) is the nearest point of the
 *   centerline, rho = |x - c(s)| and phi the angle of x - c(s) from N towards B.
 * - The wall radius is R(s, phi) = R0(s) - sum_k h_k S_k(s) A_k(phi), R0 = LumenRadius or the
 *   RadiusProfile's smoothsteps through its knots. Fold k spans
 *   |s - s_k| <= w_k / 2 with its crest (S_k = 1) at s_k; its profile S_k is the half-sine
 *   cos(pi (s - s_k) / w_k) (HalfSine, the paper's fold: it meets the wall at an angle) or the
 *   raised cosine (1 + cos(2 pi (s - s_k) / w_k)) / 2 (RaisedCosine: smooth at the base).
 *   A_k is 1 for a full ring; for a partial fold of extent e it is 1 within pi e / 2 of the
 *   fold's angle and falls by a raised cosine to 0 at pi e.
 * - A polyp is a ball of radius r centred on the wall point at (s_p, phi_p); the part inside
 *   the lumen protrudes towards the centerline.
 * - Implicit value (tissue positive, air negative): G = max(rho - R(s, phi), r_p - |x - P_p|).
 *   SignedDistance is a first-order distance derived from it, zero exactly on the wall;
 *   ExactSignedDistance is the true distance near the wall.
 * - The colon lies in a body of soft tissue, an elliptic cylinder centred in the volume whose
 *   corners are air outside the body.
 *
 * Image: HU(x) = T + (A - T) Phi(-d / sigma) + (O - T) Phi(-d_body / sigma) + noise, with T, A,
 * O the tissue, lumen-air and outside-air values, Phi the standard normal CDF, sigma the
 * partial-volume blur and d_body the signed distance to the body's surface (positive inside):
 * the mid value (A + T) / 2 lies exactly on the analytic wall. The Gaussian noise (NoiseSigma)
 * is drawn per z-slice from a generator seeded by (RandomSeed, slice index), so a seed gives
 * the same volume for any number of threads and slabs. Values are float and are not clamped.
 *
 * Labels (per voxel): FeatureId 0 is the wall, folds are 1..nf in spec order, polyps
 * nf+1..nf+np. A voxel within (r + one voxel) of a polyp's centre gets the polyp's id;
 * otherwise, within LabelBand of the wall (either side), the id of the fold whose s-range and
 * angular range contain its (s, phi). FeatureType is 0 wall, 1 fold, 2 polyp.
 *
 * @sa Documentation/Design/Phantoms.md: the model in full, its accuracy, the presets, and how
 * the volume is generated quickly.
 */
#ifndef FoldRemoval_ColonPhantom_h
#define FoldRemoval_ColonPhantom_h

#include "RotationMinimizingFrame.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace foldremoval
{

enum class ColonPathShape
{
  Straight = 0,  ///< along z through the volume's centre
  SCurve = 1,    ///< along z, x = 0.12 Ex sin(2 pi u), y = 0.16 Ey (sin(pi u) - 1/2), u in [0, 1]
  SharpBend = 2, ///< in along +z, a quarter circle of radius 2 R0 in the x-z plane, out along +x
  /// A whole colon's course in an abdominal volume (Documentation/Design/Phantoms.md): in
  /// through the low z face (rectum), sigmoid loop, descending colon up the +x side, splenic
  /// flexure, transverse colon sagging towards -y, hepatic flexure, ascending colon down the -x
  /// side, caecum out through the low z face; straight runs joined by circular bends.
  WholeColon = 3
};

enum class PolypPlacement
{
  Wall = 0,      ///< on the wall, outside every fold's footprint
  FoldCrest = 1, ///< on a fold, within a fifth of its width from the crest
  FoldSide = 2   ///< on a fold's flank, between a fifth and a half of its width from the crest
};

/// The shape of a fold across its width (along s); see the file's description.
enum class ColonFoldProfile
{
  RaisedCosine = 0, ///< h (1 + cos(2 pi (s - s_k) / w)) / 2: smooth (C1) at the base
  HalfSine = 1      ///< h cos(pi (s - s_k) / w): meets the wall at an angle
};

/// A haustral fold: a ridge of the wall around the centerline, indenting the lumen.
struct ColonFold
{
  double ArcLength;           ///< s of the crest, mm from where the centerline enters
  double Width;               ///< extent in s, mm
  double Height;              ///< how far the crest reaches in from the wall, mm
  double AngularExtent = 1.0; ///< fraction of the circumference, (0, 1]; 1 = full ring
  double Angle = 0.0;         ///< angular centre phi of a partial fold, rad
};

/// A sessile polyp: a ball of Radius centred on the wall point at (ArcLength, Angle).
struct ColonPolyp
{
  double ArcLength; ///< mm
  double Angle;     ///< rad, from the frame's Normal towards its Binormal
  double Radius;    ///< mm
  PolypPlacement Placement = PolypPlacement::Wall;
};

/**
 * Tagged residual fluid (oral contrast): the lumen where Gravity . x > Level holds fluid of
 * HU instead of air, below a horizontal air-fluid level. Gravity is a world direction
 * (normalised when used), by default +y, the patient's posterior axis of a supine scan in
 * DICOM patient coordinates (LPS). The wall under the fluid is the same analytic wall.
 */
struct ColonTaggedFluid
{
  bool Enabled = false;
  double HU = 700.0; ///< tagged fluid is about 450 to 950 HU
  std::array<double, 3> Gravity{ { 0.0, 1.0, 0.0 } };
  double Level = 0.0; ///< mm along Gravity (world coordinates)
};

/**
 * A collapsed segment: R(s, phi) -= Depth (1 + cos(2 pi (s - ArcLength) / Width)) / 2 for
 * |s - ArcLength| <= Width / 2. Where R < 0 the lumen is closed, which splits its air into
 * two components.
 */
struct ColonCollapse
{
  bool Enabled = false;
  double ArcLength = 0.0; ///< centre, mm
  double Width = 20.0;    ///< mm
  double Depth = 14.0;    ///< mm; more than LumenRadius closes the lumen
};

/**
 * A loop of small bowel: a capsule of air (the points within Radius of the segment from
 * Start to End, world mm) in the soft tissue outside the colon.
 */
struct ColonSmallBowel
{
  bool Enabled = false;
  std::array<double, 3> Start{ { 0.0, 0.0, 0.0 } };
  std::array<double, 3> End{ { 0.0, 0.0, 0.0 } };
  double Radius = 6.0; ///< mm
};

/**
 * A rectal catheter: a plastic tube around the centerline from where the colon enters the
 * volume (s < 0 included) to its open tip at s = TipArcLength; its wall is the annulus
 * InnerRadius <= rho <= OuterRadius (tube coordinates), air inside.
 */
struct ColonCatheter
{
  bool Enabled = false;
  double TipArcLength = 25.0; ///< mm
  double OuterRadius = 3.5;   ///< mm
  double InnerRadius = 2.25;  ///< mm
  double HU = 60.0;           ///< plastic, about 0 to +100 HU
};

/// A knot of the lumen radius along the colon: R0 = Radius at s = ArcLength.
struct ColonRadiusKnot
{
  double ArcLength; ///< mm from where the centerline enters
  double Radius;    ///< mm
};

struct ColonPhantomSpec
{
  std::array<int, 3> Dimensions{ { 80, 80, 100 } };   ///< voxels
  std::array<double, 3> Spacing{ { 0.8, 0.8, 1.0 } }; ///< mm
  std::array<double, 3> Origin{ { 0.0, 0.0, 0.0 } };  ///< mm, centre of voxel (0, 0, 0)
  ColonPathShape Shape = ColonPathShape::SCurve;
  double LumenRadius = 11.0; ///< R0, wall radius between folds, mm
  /// When not empty, R0 varies along the colon in place of LumenRadius: the knots' radii at
  /// their arc lengths (increasing), joined by smoothsteps (C1), constant before the first
  /// knot and after the last.
  std::vector<ColonRadiusKnot> RadiusProfile;
  ColonFoldProfile FoldProfile = ColonFoldProfile::HalfSine; ///< of every fold
  std::vector<ColonFold> Folds;
  std::vector<ColonPolyp> Polyps;
  double LumenAirHU = -1000.0;
  double TissueHU = 40.0;
  double OutsideAirHU = -1000.0;
  double BlurSigma = 0.6;   ///< partial-volume blur, mm (0 = sharp)
  double NoiseSigma = 25.0; ///< HU
  std::uint64_t RandomSeed = 1;
  double LabelBand = 3.0;      ///< labels reach this far from the wall on either side, mm
  double CenterlineStep = 0.5; ///< sample spacing of TrueCenterline(), mm
  int NumberOfThreads = 0;     ///< 0 = all hardware threads
  // What a real scan has besides the colon's air (the Realistic presets); all off by default.
  ColonTaggedFluid Fluid;
  ColonCollapse Collapse;
  ColonSmallBowel SmallBowel;
  ColonCatheter Catheter;
};

/// Generic feature layout used by the presets and the ParaView source.
struct ColonFeatureLayout
{
  int NumberOfFolds = 4;
  double FoldHeight = 4.0; ///< mm
  double FoldWidth = 8.0;  ///< mm
  bool PartialFolds =
    true; ///< every third fold (the 2nd, 5th, ...) spans a third of the circumference
  /// When not empty, exactly these folds (0-based, in order along the colon) are partial, in
  /// place of PartialFolds' every third one.
  std::vector<int> PartialFoldIndices;
  /// Angular centres of the partial folds in turn (cycled), rad; empty: 0, 2 pi / 3, 4 pi / 3.
  std::vector<double> PartialFoldAngles;
  double PolypRadius = 4.0; ///< mm (0 = no polyps)
  /// Added to the angle of every polyp on the wall or on a full ring, rad (a polyp on a
  /// partial fold sits at the fold's angular centre).
  double PolypAngleOffset = 0.0;
  /// Polyps in every PolypGroupStride-th group of four folds only (1: every group).
  int PolypGroupStride = 1;
};

/**
 * Places NumberOfFolds folds evenly along the centerline inside the volume (ends kept clear
 * by half a fold width plus the face's obliquity), the partial ones (PartialFoldIndices, or
 * every third with PartialFolds) at PartialFoldAngles in turn, and polyps in groups of four
 * folds: one on the wall between folds 4k and 4k+1, one on the crest of fold 4k+2 and one on
 * the near side of fold 4k+3 (angles vary between groups). Replaces spec.Folds and
 * spec.Polyps. Throws std::invalid_argument when the volume or the layout is unusable.
 */
void LayOutColonFeatures(ColonPhantomSpec& spec, const ColonFeatureLayout& layout);

enum class ColonPhantomPreset
{
  Test = 0, ///< 80 x 80 x 100 voxels of 0.8 x 0.8 x 1.0 mm, S-curve, R0 11 mm, 4 folds, 3 polyps
  Benchmark =
    1, ///< 512 x 512 x 400 voxels of 0.7 x 0.7 x 1.0 mm, S-curve, R0 12 mm, 16 folds, 12 polyps
  SharpBend = 2, ///< 128 x 64 x 112 voxels of 0.8 x 0.8 x 1.0 mm, bend radius 2 R0 = 22 mm, 4 folds
  /// As Test, but folds 2 to 4 are partial (a third of the circumference, at 0, -90 and -150
  /// degrees) and fold 1 a full ring; polyps on the wall (at -90 degrees), on fold 3's crest and
  /// on fold 4's side. The angles keep the partial folds and polyps clear of the main job's
  /// default cut (Documentation/Design/Phantoms.md).
  PartialFolds = 3,
  /// Test's geometry 80 x 80 x 120 voxels long, with tagged fluid (700 HU) pooled in the
  /// middle, a collapsed segment between folds 3 and 4, a small-bowel loop 4 mm outside the
  /// wall and a rectal catheter at the entry (Documentation/Design/Phantoms.md).
  Realistic = 4,
  /// Benchmark's volume and features with Realistic's fluid, collapse, small bowel, catheter.
  RealisticBenchmark = 5,
  /// A whole colon, about 1.5 m: 512 x 512 x 600 voxels of 0.7 x 0.7 x 1.0 mm, the WholeColon
  /// path (sharp flexures), R0 from 12 mm (sigmoid) to 22 mm (caecum), 66 folds (44 partial),
  /// 12 polyps on the wall, crests and sides (Documentation/Design/Phantoms.md).
  WholeColon = 6
};

/**
 * Adds Realistic's tagged fluid, collapse, small bowel and catheter to a spec whose folds are
 * laid out (at least 2 folds): fluid depth a half of R0 at the lowest point of the lumen along
 * +y, the collapse between the last two folds, the small bowel half-way along on the -y side,
 * the catheter up to 25 mm or to 3 mm before the second fold's base. Throws
 * std::invalid_argument when they do not fit.
 */
void AddRealisticFeatures(ColonPhantomSpec& spec);

ColonPhantomSpec ColonPhantomPresetSpec(ColonPhantomPreset preset);
ColonFeatureLayout ColonPhantomPresetLayout(ColonPhantomPreset preset);

/// Tube coordinates and ground truth at a point.
struct ColonWallQuery
{
  double ArcLength;      ///< s of the nearest centerline point, mm
  double Angle;          ///< phi, rad in (-pi, pi]
  double RadialDistance; ///< rho, mm
  double WallRadius;     ///< R(s, phi), mm (folds included, polyps not)
  double ImplicitValue;  ///< max(rho - R, polyp terms), mm; > 0 in tissue
  double SignedDistance; ///< distance-like, > 0 in tissue, mm
  double BodyDistance;   ///< approximate signed distance to the body surface, > 0 inside, mm
  int FeatureId;
  int FeatureType;
  Eigen::Vector3d CenterlinePoint;
};

/// The true centerline sampled inside the volume (from face to face).
struct ColonCenterline
{
  std::vector<Eigen::Vector3d> Points;
  std::vector<double> ArcLength; ///< mm, 0 at the entry face
  std::vector<double>
    Radius; ///< distance from the point to the nearest wall point (polyps included), mm
  std::vector<Frame>
    Frames; ///< rotation-minimizing frame; phi is measured from Normal towards Binormal
};

/**
 * Nominal geometry of one feature, one record per FeatureId (record 0 is the wall).
 * - wall:  ArcLength = 0, Width = centerline length inside the volume, Radius = R0,
 *          AngularExtent = 1, Center = centerline point half-way along.
 * - fold:  ArcLength = crest s, Angle = angular centre (0 for full rings), Width = w,
 *          Height = h, AngularExtent = e, Center = crest point on the wall at the angular centre.
 * - polyp: ArcLength, Angle as given, Width = diameter 2r, Height = r, Radius = r,
 *          AngularExtent = 2r / (2 pi R) (its share of the circumference), Center = sphere
 *          centre (on the wall), Placement, HostId = the fold it sits on (0 = wall).
 */
struct ColonFeature
{
  int Id;
  int Type;      ///< 0 wall, 1 fold, 2 polyp
  int Placement; ///< polyps: PolypPlacement; -1 otherwise
  int HostId;    ///< polyps: FeatureId of the fold they sit on, 0 on the wall; -1 otherwise
  double ArcLength, Angle, Width, Height, AngularExtent, Radius;
  Eigen::Vector3d Center;
  std::string Description;
};

/// Called on the calling thread with the fraction done; return false to abort.
using ColonProgressCallback = std::function<bool(double)>;

class ColonPhantom
{
public:
  /// Validates the spec; throws std::invalid_argument naming the problem and the fix.
  explicit ColonPhantom(const ColonPhantomSpec& spec);

  const ColonPhantomSpec& Spec() const { return this->Specification; }
  std::int64_t NumberOfVoxels() const;

  /// Length of the centerline inside the volume, mm.
  double CenterlineLength() const { return this->ExitArcLength; }
  /// Smallest radius of curvature of the centerline inside the volume, mm.
  double MinimumBendRadius() const { return this->MinBendRadius; }

  Eigen::Vector3d CenterlinePoint(double s) const;
  Frame FrameAt(double s) const;
  /// R0(s): the lumen radius between folds at arc length s (LumenRadius or RadiusProfile), mm.
  double LumenRadiusAt(double s) const;
  /// R(s, phi) without polyps, mm.
  double WallRadius(double s, double phi) const;
  /// The analytic wall point (without polyps) at (s, phi).
  Eigen::Vector3d WallPoint(double s, double phi) const;

  ColonWallQuery Query(const Eigen::Vector3d& x) const;
  double ImplicitValue(const Eigen::Vector3d& x) const { return this->Query(x).ImplicitValue; }
  double SignedDistance(const Eigen::Vector3d& x) const { return this->Query(x).SignedDistance; }
  /// The noise-free HU value at x (what a voxel centred at x holds before noise).
  double CleanHU(const Eigen::Vector3d& x) const;
  /// Distance from a lumen point to the nearest point of the wall (polyps included), mm.
  /// A brute-force search over 3 lumen radii of colon: for points anywhere in the lumen.
  double DistanceToWall(const Eigen::Vector3d& x) const;
  /**
   * Exact signed distance from a point near the wall (either side) to the lumen's boundary,
   * mm, > 0 in tissue: the boundary is the wall outside the polyps, the polyps' spheres
   * inside the lumen and the creases where they meet. A local search around x's own tube
   * coordinates, sized by the boundary point on the ray from the centerline through x: meant
   * for points within a few mm of the boundary (an upper bound beyond). Much faster than
   * DistanceToWall, which also handles lumen points only.
   */
  double ExactSignedDistance(const Eigen::Vector3d& x) const;

  /// The tagged fluid's truth: whether x (a lumen point) lies below the air-fluid level.
  bool BelowFluidLevel(const Eigen::Vector3d& x) const;
  /// Signed distance to the small bowel's air, mm, > 0 outside (+inf without one).
  double SmallBowelSignedDistance(const Eigen::Vector3d& x) const;
  /// Signed distance to the catheter's plastic, mm, > 0 outside, in tube coordinates
  /// (+inf without one).
  double CatheterSignedDistance(const Eigen::Vector3d& x) const;
  /// The arc-length interval where the collapse closes the lumen (R < 0 all round); empty
  /// (first > second) without a collapse.
  std::array<double, 2> CollapsedInterval() const;

  ColonCenterline TrueCenterline() const;
  std::vector<ColonFeature> Features() const;

  /**
   * Fills caller-allocated arrays of NumberOfVoxels() values in VTK order (x fastest):
   * HU, FeatureId, FeatureType (any of the label pointers may be null). Returns false when
   * progress() asked to abort; the arrays are then incomplete.
   */
  bool GenerateVolume(float* hu, int* featureId, int* featureType,
    const ColonProgressCallback& progress = ColonProgressCallback()) const;

  /**
   * Like GenerateVolume, for the z-slices [firstSlice, firstSlice + numberOfSlices) only: the
   * arrays hold numberOfSlices * Dimensions[0] * Dimensions[1] values (x fastest, slice
   * firstSlice first). Every voxel gets exactly the value GenerateVolume gives it (the noise is
   * seeded per slice), so the slabs of a parallel run join into the serial volume. Throws
   * std::invalid_argument for a range outside the volume or a null HU array.
   */
  bool GenerateSlices(int firstSlice, int numberOfSlices, float* hu, int* featureId,
    int* featureType, const ColonProgressCallback& progress = ColonProgressCallback()) const;

private:
  /// A point of the smooth centerline: segment index and parameter in [0, 1] on the cubic
  /// Hermite curve through the polyline's samples (C1, so tube coordinates are smooth).
  struct CurvePoint
  {
    int Segment;
    double T;
  };
  struct CurveGeometry
  {
    Eigen::Vector3d Point;
    Frame Axes; ///< Tangent of the Hermite curve, Normal/Binormal perpendicular to it
    Eigen::Vector3d Curvature; ///< dT/ds, 1/mm
    double ArcLength;
  };
  void BuildPath();
  void Validate() const;
  void ValidateFeatures();      // also computes PolypCenters
  void ValidateRealism() const; // the collapse, catheter and small bowel fit
  int Locate(double s) const;
  CurvePoint AtArcLength(double s) const;
  CurveGeometry Geometry(const CurvePoint& p) const;
  /// Nearest polyline point among segments [first, last), then Newton on the Hermite curve.
  CurvePoint Project(const Eigen::Vector3d& x, int first, int last) const;
  CurvePoint ProjectGlobal(const Eigen::Vector3d& x) const;
  ColonWallQuery Evaluate(const Eigen::Vector3d& x, const CurvePoint& p) const;
  double BodySignedDistance(const Eigen::Vector3d& x) const;
  double WallRadiusAndDerivatives(double s, double phi, double* dRds, double* dRdphi) const;
  /// R0(s) and its derivative along s.
  double BaseRadius(double s, double* dR0ds) const;
  /// Fails when two parts of the tube far apart along the colon come within their NearRadius.
  void ValidateNoSelfContact() const;
  void Label(const Eigen::Vector3d& x, double s, double phi, double signedDistance, int* id,
    int* type) const;
  double HU(double signedDistance, double bodyDistance, double lumenValue) const;
  /// What the lumen holds at x (tube coordinates s, rho): air, fluid below the level, the
  /// catheter's plastic, mixed by the blur.
  double LumenValue(const Eigen::Vector3d& x, double s, double rho) const;
  double CatheterDistance(double s, double rho) const;
  /// Adds the small bowel's air to a voxel's value.
  double AddSmallBowel(const Eigen::Vector3d& x, double value) const;
  /// Slice k into its own arrays (sliceHU[i + nx j]; the label pointers may be null).
  void GenerateSlice(int k, float* sliceHU, int* sliceFeatureId, int* sliceFeatureType,
    float* best2, int* bestVertex, float* background, const float* backgroundXY) const;

  ColonPhantomSpec Specification;
  // The extended centerline polyline: points, cumulative arc length (0 at the entry face),
  // frames, and per segment the change of the tangent per mm (curvature vector).
  std::vector<Eigen::Vector3d> Points;
  std::vector<double> S;
  std::vector<Frame> Frames;
  std::vector<int> CoarseVertices; // every CoarseStride-th sample, and the last
  int CoarseStride = 10;
  int EntryFace[2] = { -1, -1 }; // axis, side (0 low, 1 high) where the centerline enters
  int ExitFace[2] = { -1, -1 };
  double ExitArcLength = 0.0;
  double MinBendRadius = 0.0;
  std::vector<Eigen::Vector3d> PolypCenters;
  int BodyAxis = 2;
  double BodySemiAxes[2] = { 1.0, 1.0 };
  Eigen::Vector3d BoxLow, BoxHigh, BoxCenter;
  double NearRadius = 0.0; // rho beyond which a voxel is plain tissue (or outside air)
  Eigen::Vector3d Gravity{ 0.0, 1.0, 0.0 }; // the fluid's, normalised
  Eigen::Vector3d BowelLow, BowelHigh;      // the small bowel's box, blur included
};

/// Where a tube comes back to itself (FindColonSelfContact): the worst pair of points.
struct ColonSelfContact
{
  bool Found = false;
  double ArcLength1 = 0.0, ArcLength2 = 0.0; ///< mm
  double Gap = 0.0;                          ///< distance between the two points, mm
  double Needed = 0.0;                       ///< the sum of their reaches, mm
};

/**
 * The pair of centerline points (with arc lengths, each with the reach of its tube: NearRadius
 * scaled by the local lumen radius) that are farther apart along the colon than a quarter turn
 * around both (pi / 2 times the sum of their reaches) yet closer in space than that sum, the
 * worst first. A tube whose bends are wider than its reach has no such pair by itself; one
 * that comes back to itself does. The constructor refuses a path with one.
 */
ColonSelfContact FindColonSelfContact(const std::vector<Eigen::Vector3d>& points,
  const std::vector<double>& arcLength, const std::vector<double>& reach);

/// Length of the centerline inside the volume for the spec's geometry (dimensions, spacing,
/// origin, shape, lumen radius); features are ignored. Throws like the constructor.
double ColonCenterlineLength(const ColonPhantomSpec& spec);

} // namespace foldremoval

#endif
