// contactfuse — a stable resting pose on the table for an arbitrary closed triangle mesh, so that the
// touch experiment takes a user's OBJ in whatever frame it was modelled (docs/experiment.md).
//
//   const RestingPose rest = resting_pose(mesh, "mug.obj");             RestingRule::kSettle
//   for (Eigen::Vector3d& v : mesh.vertices) v = rest.pose * v;        now on z = 0, COM above the origin
//
// Centre of mass: the volume centroid by the divergence theorem (signed tetrahedra from the vertex
// mean), uniform density. An open mesh (an edge of one triangle only) or one enclosing ~no volume
// falls back to the area centroid of its surface, and `note` says so.
// Facets: the convex hull (PCL's pcl::ConvexHull, qhull) of the vertices the triangles use; hull
// triangles whose outward normals agree within kFacetMergeRad are one facet, a convex polygon in the
// support plane of their mean normal. A facet is stable when the centre of mass, projected along its
// normal, falls strictly inside it (more than 1e-9 of the mesh's size from every edge).
// Rules (which stable facet goes down):
//   kSettle (default)       the mesh set down as it is given: the facet whose normal is nearest −z of
//                           the mesh frame, then, while the facet is unstable, a topple over the edge the
//                           centre of mass lies farthest beyond onto the hull facet across it (each
//                           topple lowers the centre of mass, so it ends). A mesh already resting on a
//                           stable face (the shipped objects) keeps its orientation: only the centring.
//   kLowestCentreOfMass     the stable facet with the lowest centre of mass over the table (the most
//                           stable; independent of the given orientation); ties within 1e-6 of the
//                           mesh's size go to the facet nearest −z of the mesh frame, then the
//                           lexicographically smallest normal.
// Yaw: the rotation is the smallest one taking the chosen facet's outward normal to −z (a facet facing
// +z turns by π about x), so the mesh's own orientation about z is kept as far as possible. Then the
// mesh is translated so that the facet lies on z = 0 (everything above) and the centre of mass is at
// x = y = 0.
// Errors (InputError naming the mesh): no triangles, an index out of range, a NaN or infinite vertex,
// a flat mesh (its vertices within 1e-6 of its size of a plane or a line). Thread-safety: pure.
#pragma once

#include <cstddef>
#include <string>

#include <Eigen/Geometry>

#include "contactfuse/model/scene.hpp"

namespace contactfuse {

enum class RestingRule { kSettle, kLowestCentreOfMass };

/// Hull triangles whose outward normals agree within this angle [rad] are one facet.
inline constexpr double kFacetMergeRad = 2e-3;

struct RestingPose {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< mesh frame → table frame
  Eigen::Vector3d centre_of_mass_m = Eigen::Vector3d::Zero();  ///< in the mesh frame
  bool volume_centroid = true;  ///< false: the area centroid (open mesh, or no volume)
  std::string note;  ///< why the area centroid was used; empty otherwise
  Eigen::Vector3d facet_normal = -Eigen::Vector3d::UnitZ();  ///< outward normal of the facet down, mesh frame
  double com_height_m = 0.0;  ///< the centre of mass above the table
  double stability_margin_m = 0.0;  ///< its projection's distance to the nearest facet edge
  int topples = 0;  ///< kSettle: topples from the first facet to the resting one
  std::size_t facets = 0, stable_facets = 0;  ///< of the hull
};

/// The resting pose of `mesh`; `name` (its file) goes in error messages and the note.
[[nodiscard]] RestingPose resting_pose(const TriangleMesh& mesh, const std::string& name,
                                       RestingRule rule = RestingRule::kSettle);

}  // namespace contactfuse
