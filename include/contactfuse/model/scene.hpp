// contactfuse — the scene around the robot: objects as triangle meshes placed by a pose, and
// a table plane, built into an Embree 3 scene once and queried in batches.
//
//   Scene scene;
//   scene.add_mesh("box", TriangleMesh::box({0.1, 0.1, 0.2}), pose);   vertices in the mesh frame
//   scene.add_table_plane(0.0, 2.0);                                    z = height, half-size [m]
//   scene.commit();
//   scene.cast_rays(rays, hits);          first hit along each ray (range generator: OGM initialisation)
//   scene.closest_points(points, r, out)  nearest surface point within r (simulator generator)
//
// Errors (a mesh with no faces, an index out of range, Embree's own device errors) are SceneError,
// with the mesh name; Embree's error callback feeds it, nothing goes to stderr.
// Thread-safety: build (add_*, commit) from one thread; after commit() the queries are const and may
// run concurrently. Batches run in the caller's TBB arena.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "contactfuse/core/errors.hpp"

namespace contactfuse {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;  ///< [m], in the mesh frame
  std::vector<Eigen::Vector3i> triangles;  ///< indices into vertices, counter-clockwise seen from outside
  /// An axis-aligned box centred on the origin with the given edge lengths [m].
  [[nodiscard]] static TriangleMesh box(const Eigen::Vector3d& size_m);
  /// Reads a Wavefront OBJ file (polygons are triangulated; mtllib lines are ignored). Throws SceneError
  /// naming the file when it is not a regular file (checked before it is opened), is larger than
  /// 256 MiB, cannot be read, is malformed, or has no faces.
  [[nodiscard]] static TriangleMesh load_obj(const std::string& path);
  /// Reads a mesh by its extension: .obj as load_obj; .stl, .ply, .dae and .off through Assimp (node
  /// transforms and a DAE's unit applied; STL, PLY and OFF have no unit and are taken as metres;
  /// points and lines dropped). Throws SceneError naming the file for the same reasons, for another
  /// extension, and for an empty file or a Git LFS pointer standing where the mesh should be.
  [[nodiscard]] static TriangleMesh load(const std::string& path);
};

/// Rays as structure-of-arrays: origin, direction (need not be unit) and the largest t to look at.
struct RayBatch {
  std::span<const double> ox, oy, oz, dx, dy, dz;
  double t_max = std::numeric_limits<double>::infinity();
  [[nodiscard]] std::size_t size() const { return ox.size(); }
};

struct RayHits {
  std::vector<double> t;  ///< hit point = origin + t·direction; +∞ for a miss
  std::vector<int> geometry;  ///< index of the mesh hit (add order), −1 for a miss
};

struct ClosestPoints {
  std::vector<double> x, y, z;  ///< nearest surface point [m]; NaN when nothing is within the radius
  std::vector<double> distance;  ///< [m]; +∞ when nothing is within the radius
  std::vector<int> geometry;  ///< −1 when nothing is within the radius
};

class Scene {
 public:
  Scene();
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;

  /// Adds a mesh transformed by `pose` (mesh frame → scene frame). Returns its geometry index.
  int add_mesh(const std::string& name, const TriangleMesh& mesh, const Eigen::Isometry3d& pose);
  /// A horizontal square at z = height_m reaching half_size_m from the origin along x and y.
  int add_table_plane(double height_m, double half_size_m);
  /// The height of the highest table plane added, if any (the range generator keeps its points clear of it).
  [[nodiscard]] std::optional<double> table_height_m() const;
  /// Builds the acceleration structure; queries need it, adding after it needs another commit().
  void commit();

  [[nodiscard]] std::size_t geometry_count() const;
  [[nodiscard]] const std::string& geometry_name(int index) const;

  void cast_rays(const RayBatch& rays, RayHits& out) const;
  void closest_points(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                      double max_distance_m, ClosestPoints& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace contactfuse
