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

}  // namespace

RestingPose resting_pose(const TriangleMesh& mesh, const std::string& name, RestingRule rule) {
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
  std::vector<int> ids;  // the vertices the triangles use
  for (int i = 0; i < n_vertices; ++i)
    if (used[static_cast<std::size_t>(i)]) ids.push_back(i);
  const auto V = [&](int i) -> const Eigen::Vector3d& { return mesh.vertices[static_cast<std::size_t>(i)]; };

  // Size and flatness: the spread of the vertices along their principal axes.
  Eigen::AlignedBox3d box;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const int i : ids) box.extend(V(i)), mean += V(i);
  mean /= static_cast<double>(ids.size());
  const double size = box.diagonal().norm();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const int i : ids) cov += (V(i) - mean) * (V(i) - mean).transpose();
  cov /= static_cast<double>(ids.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (!(size > 0) || std::sqrt(std::max(0.0, eig.eigenvalues()[0])) <= kFlatRelative * size)
    fail(name, "the mesh is flat (its vertices lie in a plane or on a line): it has no resting pose");

  RestingPose out;
  // Centre of mass, Eq. of the divergence theorem: V = Σ a·(b×c)/6, c = Σ V_t (a+b+c)/4 / V over the
  // signed tetrahedra (mean, a, b, c); the area centroid for an open mesh or one without volume.
  std::map<std::pair<int, int>, int> edge_use;
  double volume = 0.0, area = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero(), area_moment = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = V(t[0]) - mean, b = V(t[1]) - mean, c = V(t[2]) - mean;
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
  } else if (std::abs(volume) <= kNoVolumeRelative * size * size * size) {
    out.volume_centroid = false;
    out.note = "'" + name + "' encloses no volume: its centre of mass is taken as the area centroid of its surface";
  }
  if (out.volume_centroid) {
    out.centre_of_mass_m = mean + moment / volume;  // the sign of an inward-wound mesh cancels
  } else {
    if (!(area > 0)) fail(name, "the mesh has no area");
    out.centre_of_mass_m = mean + area_moment / area;
  }
  const Eigen::Vector3d com = out.centre_of_mass_m;

  // Convex hull by qhull (PCL), on the vertices relative to their mean (float precision is then relative).
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const int i : ids) {
    const Eigen::Vector3d p = V(i) - mean;
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  }
  silence_pcl_console();  // a degenerate hull's complaint is ours to word (fail() below)
  pcl::ConvexHull<pcl::PointXYZ> qhull;
  qhull.setInputCloud(cloud);
  qhull.setDimension(3);
  pcl::PointCloud<pcl::PointXYZ> hull_points;
  std::vector<pcl::Vertices> polygons;
  qhull.reconstruct(hull_points, polygons);
  pcl::PointIndices hull_ids;
  qhull.getHullPointIndices(hull_ids);
  if (polygons.empty() || hull_ids.indices.size() < 4) fail(name, "its convex hull could not be built (a flat mesh?)");
  std::vector<int> hull_vertices;  // mesh vertex ids
  for (const int h : hull_ids.indices) hull_vertices.push_back(ids[static_cast<std::size_t>(h)]);
  Eigen::Vector3d inside = Eigen::Vector3d::Zero();
  for (const int i : hull_vertices) inside += V(i);
  inside /= static_cast<double>(hull_vertices.size());

  // Hull triangles (double precision, from the mesh's own vertices), outward; merged by normal.
  std::vector<Facet> facets;
  std::vector<Eigen::Vector3d> sums;  // area-weighted normal sums
  std::vector<Eigen::Vector3d> seeds;
  std::vector<std::vector<int>> members;
  for (const pcl::Vertices& poly : polygons) {
    if (poly.vertices.size() != 3) continue;
    int t[3];
    for (int k = 0; k < 3; ++k) t[k] = hull_vertices[poly.vertices[static_cast<std::size_t>(k)]];
    Eigen::Vector3d n = (V(t[1]) - V(t[0])).cross(V(t[2]) - V(t[0]));
    const double twice_area = n.norm();
    if (!(twice_area > 1e-14 * size * size)) continue;
    n /= twice_area;
    if (n.dot(V(t[0]) - inside) < 0) n = -n;
    std::size_t f = 0;
    while (f < seeds.size() && seeds[f].dot(n) < std::cos(kFacetMergeRad)) ++f;
    if (f == seeds.size()) seeds.push_back(n), sums.emplace_back(Eigen::Vector3d::Zero()), members.emplace_back();
    sums[f] += twice_area * n;
    members[f].insert(members[f].end(), t, t + 3);
  }
  if (seeds.size() < 4) fail(name, "its convex hull has fewer than 4 facets (a flat mesh?)");
  for (std::size_t f = 0; f < seeds.size(); ++f) {
    Facet facet;
    facet.normal = sums[f].normalized();
    facet.offset = -std::numeric_limits<double>::infinity();
    for (const int i : hull_vertices) facet.offset = std::max(facet.offset, facet.normal.dot(V(i)));
    std::vector<int> on = members[f];
    for (const int i : hull_vertices)
      if (facet.normal.dot(V(i)) >= facet.offset - kPlaneRelative * size) on.push_back(i);
    std::sort(on.begin(), on.end());
    on.erase(std::unique(on.begin(), on.end()), on.end());
    facet.on_plane = on;
    // The outline in the plane's basis (u, w, n right-handed: counter-clockwise seen from outside).
    const auto [u, w] = plane_basis(facet.normal);
    std::vector<std::pair<Eigen::Vector2d, int>> pts;
    for (const int i : on) pts.push_back({Eigen::Vector2d(u.dot(V(i)), w.dot(V(i))), i});
    facet.polygon = hull_2d(std::move(pts));
    facet.com_height = facet.offset - facet.normal.dot(com);
    // Stability: the centre of mass projected along n strictly inside the outline.
    const Eigen::Vector2d p(u.dot(com), w.dot(com));
    facet.margin = -std::numeric_limits<double>::infinity();
    if (facet.polygon.size() >= 3) {
      facet.margin = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < facet.polygon.size(); ++k) {
        const Eigen::Vector3d &a3 = V(facet.polygon[k]), &b3 = V(facet.polygon[(k + 1) % facet.polygon.size()]);
        const Eigen::Vector2d a(u.dot(a3), w.dot(a3)), b(u.dot(b3), w.dot(b3));
        const Eigen::Vector2d e = b - a;
        const double d = (e.x() * (p - a).y() - e.y() * (p - a).x()) / e.norm();
        facet.margin = std::min(facet.margin, d);
      }
    }
    facet.stable = facet.margin > kStrictRelative * size;
    facets.push_back(std::move(facet));
  }
  out.facets = facets.size();
  for (const Facet& f : facets) out.stable_facets += f.stable;

  // The facet nearest the mesh's −z (ties: the lexicographically smallest normal).
  const auto nearer_down = [](const Facet& a, const Facet& b) {
    if (a.normal.z() != b.normal.z()) return a.normal.z() < b.normal.z();
    return std::lexicographical_compare(a.normal.data(), a.normal.data() + 3, b.normal.data(), b.normal.data() + 3);
  };
  const auto lowest = [&]() -> std::size_t {
    std::size_t best = facets.size();
    for (std::size_t f = 0; f < facets.size(); ++f) {
      if (!facets[f].stable) continue;
      if (best == facets.size()) {
        best = f;
        continue;
      }
      const double dh = facets[f].com_height - facets[best].com_height;
      if (dh < -kTieRelative * size || (std::abs(dh) <= kTieRelative * size && nearer_down(facets[f], facets[best])))
        best = f;
    }
    return best;
  };
  std::size_t chosen = facets.size();
  if (rule == RestingRule::kSettle) {
    std::size_t f = 0;
    for (std::size_t g = 1; g < facets.size(); ++g)
      if (nearer_down(facets[g], facets[f])) f = g;
    // Topple: over the edge the projected centre of mass lies farthest beyond, onto the facet across it.
    for (int step = 0; step <= static_cast<int>(facets.size()); ++step) {
      if (facets[f].stable) {
        chosen = f;
        break;
      }
      const Facet& cur = facets[f];
      if (cur.polygon.size() < 3) break;
      const auto [u, w] = plane_basis(cur.normal);
      const Eigen::Vector2d p(u.dot(com), w.dot(com));
      double worst = std::numeric_limits<double>::infinity();
      int ea = -1, eb = -1;
      for (std::size_t k = 0; k < cur.polygon.size(); ++k) {
        const int ia = cur.polygon[k], ib = cur.polygon[(k + 1) % cur.polygon.size()];
        const Eigen::Vector2d a(u.dot(V(ia)), w.dot(V(ia))), b(u.dot(V(ib)), w.dot(V(ib)));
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
      ++out.topples;
    }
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

  const Facet& down = facets[chosen];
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
