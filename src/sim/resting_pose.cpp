#include "contactfuse/sim/resting_pose.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/convex_hull.h>

#include "contactfuse/core/errors.hpp"
#include "util/pcl_console.hpp"

namespace contactfuse {
namespace {

constexpr double kFlatRelative = 1e-6;  ///< thickness / size below which the mesh is flat
constexpr double kNoVolumeRelative = 1e-9;  ///< |volume| / size³ below which the mesh encloses nothing
constexpr double kPlaneRelative = 1e-6;  ///< a hull vertex this close (× size) to a facet's plane is on it
constexpr double kStrictRelative = 1e-9;  ///< "strictly inside": this far (× size) from every edge
constexpr double kTieRelative = 1e-6;  ///< equal centre-of-mass heights (× size) for kLowestCentreOfMass

struct Facet {
  Eigen::Vector3d normal;  ///< outward, unit
  double offset = 0.0;  ///< support plane n·x = offset
  std::vector<int> on_plane;  ///< mesh vertex ids on the plane, sorted
  std::vector<int> polygon;  ///< the facet's outline, counter-clockwise seen from outside
  double com_height = 0.0;  ///< offset − n·c
  double margin = 0.0;  ///< signed distance of the projected centre of mass to the nearest edge
  bool stable = false;
};

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw InputError("resting pose of '" + name + "': " + what);
}

/// An orthonormal basis (u, w) of the plane with normal n, such that (u, w, n) is right-handed.
std::pair<Eigen::Vector3d, Eigen::Vector3d> plane_basis(const Eigen::Vector3d& n) {
  const Eigen::Vector3d helper = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = helper.cross(n).normalized();
  return {u, n.cross(u)};
}

/// Counter-clockwise convex hull (Andrew's monotone chain, collinear points dropped) of ids by their 2-D points.
std::vector<int> hull_2d(std::vector<std::pair<Eigen::Vector2d, int>> pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.first.x() != b.first.x() ? a.first.x() < b.first.x() : a.first.y() < b.first.y();
  });
  if (pts.size() < 3) {
    std::vector<int> out;
    for (const auto& p : pts) out.push_back(p.second);
    return out;
  }
  const auto cross = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  std::vector<std::pair<Eigen::Vector2d, int>> h(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && cross(h[k - 2].first, h[k - 1].first, p.first) <= 0) --k;
    h[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross(h[k - 2].first, h[k - 1].first, pts[i].first) <= 0) --k;
    h[k++] = pts[i];
  }
  std::vector<int> out;
  for (std::size_t i = 0; i + 1 < k; ++i) out.push_back(h[i].second);
  return out;
}

/// The smallest rotation taking unit n to −z; n = +z turns by π about x.
Eigen::Matrix3d down_rotation(const Eigen::Vector3d& n) {
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  if (n.dot(down) < -1.0 + 1e-12) return Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return Eigen::Quaterniond::FromTwoVectors(n, down).toRotationMatrix();
}

/// Mesh vertex i; only for ids used_vertex_ids has checked.
const Eigen::Vector3d& vertex(const TriangleMesh& mesh, int i) { return mesh.vertices[static_cast<std::size_t>(i)]; }

/// The vertices the triangles use, ascending; rejects what no later step could measure: no triangles, an index out
/// of range, a NaN or infinite vertex.
std::vector<int> used_vertex_ids(const TriangleMesh& mesh, const std::string& name) {
  if (mesh.triangles.empty() || mesh.vertices.empty()) fail(name, "the mesh is empty (no triangles)");
  const int n_vertices = static_cast<int>(mesh.vertices.size());
  std::vector<char> used(mesh.vertices.size(), 0);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int i = mesh.triangles[t][k];
      if (i < 0 || i >= n_vertices)
        fail(name, "triangle " + std::to_string(t) + " uses vertex " + std::to_string(i) + " of " +
                       std::to_string(n_vertices));
      if (!mesh.vertices[static_cast<std::size_t>(i)].allFinite())
        fail(name, "vertex " + std::to_string(i + 1) + " is NaN or infinite");
      used[static_cast<std::size_t>(i)] = 1;
    }
  std::vector<int> ids;
  for (int i = 0; i < n_vertices; ++i)
    if (used[static_cast<std::size_t>(i)]) ids.push_back(i);
  return ids;
}

struct VertexSpread {
  Eigen::Vector3d mean_m = Eigen::Vector3d::Zero();  ///< of the used vertices: the origin of the later sums
  double size_m = 0.0;  ///< their bounding box's diagonal: the scale of every tolerance
};

/// The mean and size of the used vertices; rejects a flat mesh (no spread along its least principal axis), which
/// has no facet to rest on.
VertexSpread vertex_spread(const TriangleMesh& mesh, const std::vector<int>& ids, const std::string& name) {
  Eigen::AlignedBox3d box;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const int i : ids) box.extend(vertex(mesh, i)), mean += vertex(mesh, i);
  mean /= static_cast<double>(ids.size());
  const double size_m = box.diagonal().norm();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const int i : ids) cov += (vertex(mesh, i) - mean) * (vertex(mesh, i) - mean).transpose();
  cov /= static_cast<double>(ids.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (!(size_m > 0) || std::sqrt(std::max(0.0, eig.eigenvalues()[0])) <= kFlatRelative * size_m)
    fail(name, "the mesh is flat (its vertices lie in a plane or on a line): it has no resting pose");
  return {mean, size_m};
}

/// Sets out.centre_of_mass_m, and out.volume_centroid and out.note when the volume centroid cannot be had.
void set_centre_of_mass(const TriangleMesh& mesh, const std::string& name, const VertexSpread& spread,
                        RestingPose& out) {
  const Eigen::Vector3d& mean = spread.mean_m;
  const double size_m = spread.size_m;
  // Centre of mass, Eq. of the divergence theorem: V = Σ a·(b×c)/6, c = Σ V_t (a+b+c)/4 / V over the
  // signed tetrahedra (mean, a, b, c); the area centroid for an open mesh or one without volume.
  std::map<std::pair<int, int>, int> edge_use;
  double volume = 0.0, area = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero(), area_moment = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = vertex(mesh, t[0]) - mean, b = vertex(mesh, t[1]) - mean, c = vertex(mesh, t[2]) - mean;
    const double v6 = a.dot(b.cross(c));
    volume += v6 / 6, moment += v6 / 6 * (a + b + c) / 4;
    const double ta = (b - a).cross(c - a).norm() / 2;
    area += ta, area_moment += ta * (a + b + c) / 3;
    for (int k = 0; k < 3; ++k) ++edge_use[std::minmax(t[k], t[(k + 1) % 3])];
  }
  std::size_t open_edges = 0;
  for (const auto& [edge, count] : edge_use) open_edges += count == 1;
  if (open_edges > 0) {
    out.volume_centroid = false;
    out.note = "'" + name + "' is open (" + std::to_string(open_edges) +
               " edges belong to one triangle only): its centre of mass is taken as the area centroid of its surface";
  } else if (std::abs(volume) <= kNoVolumeRelative * size_m * size_m * size_m) {
    out.volume_centroid = false;
    out.note = "'" + name + "' encloses no volume: its centre of mass is taken as the area centroid of its surface";
  }
  if (out.volume_centroid) {
    out.centre_of_mass_m = mean + moment / volume;  // the sign of an inward-wound mesh cancels
  } else {
    if (!(area > 0)) fail(name, "the mesh has no area");
    out.centre_of_mass_m = mean + area_moment / area;
  }
}

struct Hull {
  std::vector<pcl::Vertices> polygons;  ///< qhull's facets, indices into `vertices`
  std::vector<int> vertices;  ///< mesh vertex ids
  Eigen::Vector3d inside_m = Eigen::Vector3d::Zero();  ///< the mean of `vertices`: inside, to orient normals outward
};

/// The convex hull by qhull (PCL), on the vertices relative to their mean (float precision is then relative).
Hull convex_hull(const TriangleMesh& mesh, const std::vector<int>& ids, const Eigen::Vector3d& mean_m,
                 const std::string& name) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const int i : ids) {
    const Eigen::Vector3d p = vertex(mesh, i) - mean_m;
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  silence_pcl_console();  // a degenerate hull's complaint is ours to word (fail() below)
  pcl::ConvexHull<pcl::PointXYZ> qhull;
  qhull.setInputCloud(cloud);
  qhull.setDimension(3);
  pcl::PointCloud<pcl::PointXYZ> hull_points;
  Hull hull;
  qhull.reconstruct(hull_points, hull.polygons);
  pcl::PointIndices hull_ids;
  qhull.getHullPointIndices(hull_ids);
  if (hull.polygons.empty() || hull_ids.indices.size() < 4)
    fail(name, "its convex hull could not be built (a flat mesh?)");
  for (const int h : hull_ids.indices) hull.vertices.push_back(ids[static_cast<std::size_t>(h)]);
  for (const int i : hull.vertices) hull.inside_m += vertex(mesh, i);
  hull.inside_m /= static_cast<double>(hull.vertices.size());
  return hull;
}

struct NormalGroups {
  std::vector<Eigen::Vector3d> sums;  ///< area-weighted outward normal sums
  std::vector<std::vector<int>> members;  ///< the mesh vertex ids of the group's triangles, with repeats
};

/// Hull triangles (double precision, from the mesh's own vertices), outward, grouped by normal so that a face
/// qhull split into triangles becomes one facet; rejects a hull of fewer than 4 groups.
NormalGroups group_hull_triangles(const TriangleMesh& mesh, const Hull& hull, double size_m, const std::string& name) {
  NormalGroups groups;
  std::vector<Eigen::Vector3d> seeds;  // each group's first normal, which later triangles are compared with
  for (const pcl::Vertices& poly : hull.polygons) {
    if (poly.vertices.size() != 3) continue;
    int t[3];
    for (int k = 0; k < 3; ++k) t[k] = hull.vertices[poly.vertices[static_cast<std::size_t>(k)]];
    Eigen::Vector3d n = (vertex(mesh, t[1]) - vertex(mesh, t[0])).cross(vertex(mesh, t[2]) - vertex(mesh, t[0]));
    const double twice_area = n.norm();
    if (!(twice_area > 1e-14 * size_m * size_m)) continue;
    n /= twice_area;
    if (n.dot(vertex(mesh, t[0]) - hull.inside_m) < 0) n = -n;
    std::size_t f = 0;
    while (f < seeds.size() && seeds[f].dot(n) < std::cos(kFacetMergeRad)) ++f;
    if (f == seeds.size())
      seeds.push_back(n), groups.sums.emplace_back(Eigen::Vector3d::Zero()), groups.members.emplace_back();
    groups.sums[f] += twice_area * n;
    groups.members[f].insert(groups.members[f].end(), t, t + 3);
  }
  if (seeds.size() < 4) fail(name, "its convex hull has fewer than 4 facets (a flat mesh?)");
  return groups;
}

/// The facet of one normal group: its support plane, outline, centre-of-mass height and stability margin.
Facet make_facet(const TriangleMesh& mesh, const std::vector<int>& hull_vertices, const Eigen::Vector3d& normal_sum,
                 const std::vector<int>& members, const Eigen::Vector3d& com_m, double size_m) {
  Facet facet;
  facet.normal = normal_sum.normalized();
  facet.offset = -std::numeric_limits<double>::infinity();
  for (const int i : hull_vertices) facet.offset = std::max(facet.offset, facet.normal.dot(vertex(mesh, i)));
  std::vector<int> on = members;
  for (const int i : hull_vertices)
    if (facet.normal.dot(vertex(mesh, i)) >= facet.offset - kPlaneRelative * size_m) on.push_back(i);
  std::sort(on.begin(), on.end());
  on.erase(std::unique(on.begin(), on.end()), on.end());
  facet.on_plane = on;
  // The outline in the plane's basis (u, w, n right-handed: counter-clockwise seen from outside).
  const auto [u, w] = plane_basis(facet.normal);
  std::vector<std::pair<Eigen::Vector2d, int>> pts;
  for (const int i : on) pts.push_back({Eigen::Vector2d(u.dot(vertex(mesh, i)), w.dot(vertex(mesh, i))), i});
  facet.polygon = hull_2d(std::move(pts));
  facet.com_height = facet.offset - facet.normal.dot(com_m);
  // Stability: the centre of mass projected along n strictly inside the outline.
  const Eigen::Vector2d p(u.dot(com_m), w.dot(com_m));
  facet.margin = -std::numeric_limits<double>::infinity();
  if (facet.polygon.size() >= 3) {
    facet.margin = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < facet.polygon.size(); ++k) {
      const Eigen::Vector3d &a3 = vertex(mesh, facet.polygon[k]),
                            &b3 = vertex(mesh, facet.polygon[(k + 1) % facet.polygon.size()]);
      const Eigen::Vector2d a(u.dot(a3), w.dot(a3)), b(u.dot(b3), w.dot(b3));
      const Eigen::Vector2d e = b - a;
      const double d = (e.x() * (p - a).y() - e.y() * (p - a).x()) / e.norm();
      facet.margin = std::min(facet.margin, d);
    }
  }
  facet.stable = facet.margin > kStrictRelative * size_m;
  return facet;
}

/// Whether facet a faces nearer the mesh's −z than b (ties: the lexicographically smaller normal).
bool nearer_down(const Facet& a, const Facet& b) {
  if (a.normal.z() != b.normal.z()) return a.normal.z() < b.normal.z();
  return std::lexicographical_compare(a.normal.data(), a.normal.data() + 3, b.normal.data(), b.normal.data() + 3);
}

/// kSettle: from the facet nearest the mesh's −z, topples (counted in `topples`) while the facet is unstable; the
/// stable facet it ends on, or facets.size() when a topple would not lower the centre of mass.
std::size_t settle_by_toppling(const TriangleMesh& mesh, const std::vector<Facet>& facets, const Eigen::Vector3d& com_m,
                               int& topples) {
  std::size_t f = 0;
  for (std::size_t g = 1; g < facets.size(); ++g)
    if (nearer_down(facets[g], facets[f])) f = g;
  // Topple: over the edge the projected centre of mass lies farthest beyond, onto the facet across it.
  for (int step = 0; step <= static_cast<int>(facets.size()); ++step) {
    if (facets[f].stable) return f;
    const Facet& cur = facets[f];
    if (cur.polygon.size() < 3) break;
    const auto [u, w] = plane_basis(cur.normal);
    const Eigen::Vector2d p(u.dot(com_m), w.dot(com_m));
    double worst = std::numeric_limits<double>::infinity();
    int ea = -1, eb = -1;
    for (std::size_t k = 0; k < cur.polygon.size(); ++k) {
      const int ia = cur.polygon[k], ib = cur.polygon[(k + 1) % cur.polygon.size()];
      const Eigen::Vector2d a(u.dot(vertex(mesh, ia)), w.dot(vertex(mesh, ia))),
          b(u.dot(vertex(mesh, ib)), w.dot(vertex(mesh, ib)));
      const Eigen::Vector2d e = b - a;
      const double d = (e.x() * (p - a).y() - e.y() * (p - a).x()) / e.norm();
      if (d < worst) worst = d, ea = ia, eb = ib;
    }
    std::size_t next = facets.size();
    for (std::size_t g = 0; g < facets.size(); ++g) {
      if (g == f) continue;
      const auto& on = facets[g].on_plane;
      if (!std::binary_search(on.begin(), on.end(), ea) || !std::binary_search(on.begin(), on.end(), eb)) continue;
      if (next == facets.size() || facets[g].normal.dot(cur.normal) > facets[next].normal.dot(cur.normal)) next = g;
    }
    if (next == facets.size() || facets[next].com_height >= cur.com_height) break;  // no lower facet: give up
    f = next;
    ++topples;
  }
  return facets.size();
}

/// The index of the facet that goes down by `rule`, falling back (and saying so in out.note) to the lowest stable
/// facet, then to the lowest facet of all; counts kSettle's topples in out.topples.
std::size_t choose_facet(const TriangleMesh& mesh, const std::vector<Facet>& facets, const Eigen::Vector3d& com_m,
                         double size_m, RestingRule rule, const std::string& name, RestingPose& out) {
  const auto lowest = [&]() -> std::size_t {
    std::size_t best = facets.size();
    for (std::size_t f = 0; f < facets.size(); ++f) {
      if (!facets[f].stable) continue;
      if (best == facets.size()) {
        best = f;
        continue;
      }
      const double dh = facets[f].com_height - facets[best].com_height;
      if (dh < -kTieRelative * size_m ||
          (std::abs(dh) <= kTieRelative * size_m && nearer_down(facets[f], facets[best])))
        best = f;
    }
    return best;
  };
  std::size_t chosen = facets.size();
  if (rule == RestingRule::kSettle) {
    chosen = settle_by_toppling(mesh, facets, com_m, out.topples);
    if (chosen == facets.size()) {
      chosen = lowest();
      if (!out.note.empty()) out.note += "; ";
      out.note += "settling '" + name +
                  "' from its given orientation did not end on a stable facet: it rests on the one with the lowest "
                  "centre of mass";
    }
  } else {
    chosen = lowest();
  }
  if (chosen == facets.size()) {  // no facet strictly stable (a balance on an edge): the lowest centre of mass
    chosen = 0;
    for (std::size_t f = 1; f < facets.size(); ++f)
      if (facets[f].com_height < facets[chosen].com_height) chosen = f;
    if (!out.note.empty()) out.note += "; ";
    out.note += "'" + name + "' has no strictly stable facet: it rests on the one with the lowest centre of mass";
  }
  return chosen;
}

}  // namespace

RestingPose resting_pose(const TriangleMesh& mesh, const std::string& name, RestingRule rule) {
  const std::vector<int> ids = used_vertex_ids(mesh, name);
  const VertexSpread spread = vertex_spread(mesh, ids, name);
  RestingPose out;
  set_centre_of_mass(mesh, name, spread, out);
  const Eigen::Vector3d com = out.centre_of_mass_m;

  // The facets: the hull's triangles grouped by outward normal, each group a convex polygon in its support plane.
  const Hull hull = convex_hull(mesh, ids, spread.mean_m, name);
  const NormalGroups groups = group_hull_triangles(mesh, hull, spread.size_m, name);
  std::vector<Facet> facets;
  for (std::size_t f = 0; f < groups.sums.size(); ++f)
    facets.push_back(make_facet(mesh, hull.vertices, groups.sums[f], groups.members[f], com, spread.size_m));
  out.facets = facets.size();
  for (const Facet& f : facets) out.stable_facets += f.stable;

  const Facet& down = facets[choose_facet(mesh, facets, com, spread.size_m, rule, name, out)];
  out.facet_normal = down.normal;
  out.com_height_m = down.com_height;
  out.stability_margin_m = down.margin;
  const Eigen::Matrix3d R = down_rotation(down.normal);
  const Eigen::Vector3d c = R * com;
  out.pose.linear() = R;
  out.pose.translation() = Eigen::Vector3d(-c.x(), -c.y(), down.offset);  // (R v).z = −n·v ≥ −offset
  return out;
}

}  // namespace contactfuse
