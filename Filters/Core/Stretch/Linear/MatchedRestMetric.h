/**
 * @file MatchedRestMetric.h
 * @brief The rest metric of a coarse simulation mesh matched to the finer mesh it was coarsened
 * from: per coarse triangle the squared rest lengths of its edges, fitted to the finer mesh's
 * rest lengths, so that the coarse sheet keeps the finer sheet's rest area (its small bumps'
 * slack), VTK-free.
 *
 * A coarse facet is a chord of the finer surface: its rest edges are shorter than the finer
 * sheet's arcs between the same points, and its area falls short of the finer area it
 * represents. Under tension the finer sheet first takes that slack up at almost no cost (its
 * bumps flatten), so at a given load its points lie further apart than a coarse mesh that
 * measures its strain from the chords would put them. The matched metric measures the coarse
 * strain from the finer sheet's lengths instead: every finer edge is mapped onto the coarse
 * rest surface (its points' closest points, MeshCoarsening::Weights), written in the frame of
 * the coarse triangle that hosts its finer triangle, and the metric G (symmetric 2 x 2, the
 * identity for the coarse triangle's own shape) is the least-squares fit of |fine edge|^2 =
 * d^T G d over those edges, relative errors, weighted by the finer triangles' areas. Its
 * eigenvalues are kept in [MinimumMetricEigenvalue, MaximumMetricEigenvalue]. A coarse triangle
 * that hosts no finer triangle, or whose fit is ill-posed, keeps its own shape (G = I).
 *
 * The coarse rest positions are then not stress-free: the coarse sheet is compressed against
 * its metric by the slack and takes it up as the finer sheet does, by expanding
 * (QuasistaticSolver's nested iteration, Documentation/Design/Stretch.md, "Multilevel solve").
 *
 * @sa MeshCoarsening.h, StretchProblem.h (BuildProblem's rest lengths)
 */
#ifndef FoldRemoval_MatchedRestMetric_h
#define FoldRemoval_MatchedRestMetric_h

#include "MeshCoarsening.h"

#include <Eigen/Core>

#include <vector>

namespace foldremoval
{

/// Bounds on the eigenvalues of a matched metric (squared length ratios).
constexpr double MinimumMetricEigenvalue = 0.99;
constexpr double MaximumMetricEigenvalue = 1.05;

/// Squared rest lengths of the edges (0-1, 1-2, 2-0) of every triangle of mesh.
std::vector<Eigen::Vector3d> GeometricRestLengths(const TriangleMesh& mesh);

/// Squared rest lengths (edges 0-1, 1-2, 2-0) of every coarse triangle, matched to the fine
/// mesh (fine: the mesh the coarsening was made from; fineLengths: its triangles' squared rest
/// lengths, GeometricRestLengths(fine) or its own matched ones).
std::vector<Eigen::Vector3d> MatchedRestLengths(const MeshCoarsening& coarsening,
  const TriangleMesh& fine, const std::vector<Eigen::Vector3d>& fineLengths);

/// The rest area of a triangle with these squared edge lengths (Heron), mm^2; 0 if degenerate.
double AreaFromSquaredLengths(const Eigen::Vector3d& squaredLengths);

} // namespace foldremoval

#endif
