/**
 * @file SheetHeightField.h
 * @brief A flattened colon sheet read as a height field on a regular grid, VTK-free: the
 * pieces Fold Growth (Stretch) and the sheet detector of Fold Metrics (Metrics) share.
 *
 * The sheet's frame is the stretch axis a, the circumferential direction c = n x a and the
 * sheet's area-weighted mean normal n (the side folds rise to). Its points' coordinates in
 * that frame, (s, v, height), are rasterized on a grid over (s, v); empty nodes are NaN. On
 * that grid:
 *   - the base is a grey opening of the height along a with a window of the maximum fold
 *     width, smoothed by a 2 mm box: it follows the wall under anything narrower along the
 *     axis (folds, polyps) and the wall's own slow changes;
 *   - polyps are found as the spheres fitted to curvature caps, domes that stand above their
 *     surroundings along and across the axis, and compact bumps off the sheet's edge;
 *   - the fold part is the height above the base with the polyps filled in across the axis.
 *
 * @sa FoldGrowth.h, SheetFeatureDetection.h
 */
#ifndef FoldRemoval_SheetHeightField_h
#define FoldRemoval_SheetHeightField_h

#include "TriangleMesh.h"

#include <Eigen/Core>

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace foldremoval
{
namespace sheet
{

/// The problem with the options every height-field reading shares (the stretch axis, the
/// base's window Maximum Fold Width and the polyps' window Maximum Polyp Diameter, both mm), or
/// an empty string.
std::string ValidateHeightFieldWindows(
  const Eigen::Vector3d& axis, double maximumFoldWidth, double maximumPolypDiameter);

/// A length in mm as a number of grid nodes (half of it on either side of a node), at least 1.
int Nodes(double mm, double spacing);

/// The sheet's frame: the axis a, the circumferential direction c and the normal n.
struct SheetFrame
{
  Eigen::Vector3d A, C, N;
};

/// A scalar field on the regular grid over (a, c); NaN outside the sheet.
struct HeightGrid
{
  double S0 = 0.0, V0 = 0.0, Spacing = 1.0;
  int Ns = 0, Nv = 0;
  std::vector<double> Values;

  double& At(int i, int j) { return this->Values[static_cast<std::size_t>(j) * this->Ns + i]; }
  double At(int i, int j) const { return this->Values[static_cast<std::size_t>(j) * this->Ns + i]; }
};

/// The frame, or an error when the sheet has no mean normal across the axis.
std::string MakeFrame(const TriangleMesh& mesh, const Eigen::Vector3d& axis, SheetFrame& frame);

/// The grid covering the sheet's (a, c) extent; an error when it would be too large.
std::string MakeGrid(const PointMatrix& sac, double spacing, HeightGrid& grid);

/// The sheet's height at each grid node it covers (the highest where it overhangs).
void RasterizeHeights(const TriangleMesh& mesh, const PointMatrix& sac, HeightGrid& grid);

/// Grey opening along one grid direction over +-radius nodes, ignoring empty nodes.
HeightGrid Opening1D(const HeightGrid& in, bool alongS, int radius);

/// Box mean over +-radius nodes in both directions, ignoring empty nodes.
HeightGrid BoxSmooth(const HeightGrid& in, int radius);

/// The index of the node nearest to (s, v).
std::size_t NearestNode(const HeightGrid& g, double s, double v);

/// Bilinear value at (s, v) from the non-empty nodes around it (NaN when all four are empty).
double Sample(const HeightGrid& g, double s, double v);

/// 4-connected components of the marked nodes (labels 1-based, 0 unmarked); a component is
/// kept when keep(its nodes) says so, else unmarked.
std::vector<int> LabelComponents(const HeightGrid& grid, const std::vector<char>& marked,
  const std::function<bool(const std::vector<std::size_t>&)>& keep, int& count);

/// Per node: the nearest labelled node's label and the distance to it (mm, 8-neighbour
/// chamfer), within maximumDistance (label 0 beyond).
void NearestCap(const HeightGrid& grid, std::vector<int>& label, std::vector<double>& distance,
  double maximumDistance);

/// The sphere (centre, radius) that best fits the points (algebraic least squares); radius 0
/// when they do not determine one.
std::pair<Eigen::Vector3d, double> FitSphere(const std::vector<Eigen::Vector3d>& points);

/// The spheres of the polyp-sized caps (radius in (0.5, 0.75 maximumDiameter] mm), caps whose
/// spheres overlap merged into one (the curvature of a noisy or distorted polyp can find it
/// as several caps).
std::vector<std::pair<Eigen::Vector3d, double>> MergedCapSpheres(
  std::vector<std::vector<Eigen::Vector3d>> caps, double maximumDiameter);

/// Marks the nodes of every point of the sheet within one of the spheres (its rim included),
/// at its node and the node's neighbours.
void MarkSpheres(const TriangleMesh& mesh, const PointMatrix& sac, const HeightGrid& grid,
  const std::vector<std::pair<Eigen::Vector3d, double>>& spheres, std::vector<char>& marked);

/// Marks the domes: nodes that stand at least minimumPolypHeight above their surroundings
/// along and across the axis within half maximumPolypDiameter, grown into the connected nodes
/// that stand a quarter of it above them, within that half diameter.
void MarkDomes(const HeightGrid& above, double maximumPolypDiameter, double minimumPolypHeight,
  std::vector<char>& marked);

/// Whether node (i, j) is on the sheet's edge: on the grid's border or next to an empty node.
bool OnSheetEdge(const HeightGrid& g, int i, int j);

/// Whether node (i, j) is on the sheet's cut, its edge across the axis: on the grid's first or
/// last row across the axis, or next to an empty node across it.
bool OnSheetCut(const HeightGrid& g, int i, int j);

/// The rows (circumferential positions) the sheet covers: those with a non-empty node.
std::vector<char> SheetRows(const HeightGrid& g);

/// Whether the sheet's two cut edges (first and last rows with nodes) are one line: their
/// heights agree within 0.25 mm at the given share (nine tenths) of their common nodes (a tube
/// cut open, as Colon Flatten lays it out). firstRow and lastRow are set either way.
bool ClosedAroundTheCut(const HeightGrid& h, int& firstRow, int& lastRow, double share = 0.9);

/// The nodes standing more than a quarter of minimumPolypHeight above the base: where a bump
/// finder's components are labelled.
std::vector<char> RaisedNodes(const HeightGrid& above, double minimumPolypHeight);

/// A component of grid nodes: its extent along and across the axis (mm, from its first to its
/// last node), its highest value and whether a node lies on the sheet's edge (OnSheetEdge).
struct NodeComponentExtent
{
  double Along = 0.0, Across = 0.0, Highest = 0.0;
  bool AtEdge = false;
};
NodeComponentExtent MeasureNodeComponent(
  const HeightGrid& grid, const std::vector<std::size_t>& nodes);

/// Marks the bumps above the base that are compact in both directions (at most
/// maximumPolypDiameter along and across the axis), at least minimumPolypHeight high and off
/// the sheet's edge (a bump on the edge can be a piece of a fold the cut went through).
void MarkCompactBumps(const HeightGrid& above, double maximumPolypDiameter,
  double minimumPolypHeight, std::vector<char>& marked);

/// The field with the marked nodes filled in across the axis (along c): in each grid column,
/// linear between the nearest unmarked nodes on either side, the one side's value at the
/// sheet's edge. Along c a fold keeps its cross-section (a ridge across the axis).
HeightGrid FillAcrossAxis(const HeightGrid& in, const std::vector<char>& marked);

/// Unlabels the regions whose cap is lower than minimumHeight and renumbers the others.
void DropLowRegions(
  const HeightGrid& cap, double minimumHeight, std::vector<int>& region, int& count);

/// The sheet read as a height field: its frame, its coordinates in that frame (s, v, height),
/// the height grid, the base under the folds and polyps, and the height above it.
struct SheetGrids
{
  SheetFrame Frame;
  PointMatrix Sac;
  HeightGrid Height, Base, Above;
};

/// The grids of the sheet (see the file's description); gridSpacing 0 chooses half the mean
/// edge length, at least 0.2 mm. An error when the sheet has no common side or the grid would
/// be too large.
std::string MakeSheetGrids(const TriangleMesh& mesh, const Eigen::Vector3d& axis,
  double maximumFoldWidth, double gridSpacing, SheetGrids& g);

} // namespace sheet
} // namespace foldremoval

#endif
