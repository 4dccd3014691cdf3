#include "contactfuse/sim/sphere_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "contactfuse/core/errors.hpp"

namespace contactfuse {

TriangleMesh icosphere(double radius_m, int subdivisions) {
  if (!(std::isfinite(radius_m) && radius_m > 0)) throw InputError("icosphere: radius_m must be finite and > 0");
  if (subdivisions < 0 || subdivisions > 6) throw InputError("icosphere: subdivisions must be in [0, 6]");
  // The icosahedron: the cyclic permutations of (0, ±1, ±φ).
  const double phi = (1.0 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> v = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                                    {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                                    {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                    {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (Eigen::Vector3d& p : v) p.normalize();
  for (int level = 0; level < subdivisions; ++level) {
    std::map<std::pair<int, int>, int> midpoint;  // each edge split once, shared by its two faces
    const auto mid = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto [it, added] = midpoint.try_emplace(key, static_cast<int>(v.size()));
      if (added) v.push_back((v[static_cast<std::size_t>(a)] + v[static_cast<std::size_t>(b)]).normalized());
      return it->second;
    };
    std::vector<Eigen::Vector3i> next;
    for (const Eigen::Vector3i& t : f) {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.insert(next.end(), {{t[0], ab, ca}, {t[1], bc, ab}, {t[2], ca, bc}, {ab, bc, ca}});
    }
    f = std::move(next);
  }
  // Vertices on the unit sphere leave the faces inside it; scaling by 1/(nearest face centre's
  // distance) puts every face outside, so the mesh contains the sphere.
  double nearest = 1.0;
  TriangleMesh mesh;
  for (Eigen::Vector3i& t : f) {
    const Eigen::Vector3d &a = v[static_cast<std::size_t>(t[0])], &b = v[static_cast<std::size_t>(t[1])],
                          &c = v[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    nearest = std::min(nearest, std::abs(normal.normalized().dot(a)));  // the face plane's distance from the centre
    if (normal.dot(a + b + c) < 0) std::swap(t[1], t[2]);  // counter-clockwise seen from outside
  }
  mesh.vertices.reserve(v.size());
  for (const Eigen::Vector3d& p : v) mesh.vertices.push_back(p * (radius_m / nearest));
  mesh.triangles = std::move(f);
  return mesh;
}

int add_sphere_meshes(Scene& scene, const std::string& name, const SphereCloud& spheres, int subdivisions) {
  TriangleMesh all;
  const TriangleMesh unit = icosphere(1.0, subdivisions);
  for (std::size_t j = 0; j < spheres.size(); ++j) {
    if (!(spheres.r[j] > 0)) continue;
    const int base = static_cast<int>(all.vertices.size());
    const Eigen::Vector3d centre(spheres.cx[j], spheres.cy[j], spheres.cz[j]);
    for (const Eigen::Vector3d& p : unit.vertices) all.vertices.push_back(centre + spheres.r[j] * p);
    for (const Eigen::Vector3i& t : unit.triangles) all.triangles.emplace_back(t.array() + base);
  }
  if (all.triangles.empty()) return -1;
  return scene.add_mesh(name, all, Eigen::Isometry3d::Identity());
}

}  // namespace contactfuse
