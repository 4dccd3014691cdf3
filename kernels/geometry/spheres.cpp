#include "geometry/spheres.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "blocking.hpp"

namespace contactfuse::kernels {
namespace {

constexpr Blocking kBlocking = kSphereBlocking;

/// Distance of one point to the union. Branch-free over the spheres so that the loop vectorises: a
/// minimum is exact in any order, so the SIMD reduction gives the serial loop's value bit for bit.
/// (Pruning spheres by squared gap measured no faster: the branch costs what the root saves.)
double distance_to_union(const SphereSpans& s, double px, double py, double pz) {
  double best = std::numeric_limits<double>::infinity();
  const double *cx = s.cx.data(), *cy = s.cy.data(), *cz = s.cz.data(), *r = s.r.data();
  const std::size_t n = s.size();
#pragma omp simd reduction(min : best)
  for (std::size_t j = 0; j < n; ++j) {
    const double dx = px - cx[j], dy = py - cy[j], dz = pz - cz[j];
    best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz) - r[j]);
  }
  return best;
}

}  // namespace

void signed_distance_to_spheres(const SphereSpans& spheres, const PointSpans& points, std::span<double> out) {
  for_blocks(kBlocking, points.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      out[i] = distance_to_union(spheres, points.x[i], points.y[i], points.z[i]);
  });
}

void classify_against_spheres(const SphereSpans& spheres, const PointSpans& points, double tolerance_m,
                              std::span<SurfaceClass> out) {
  // Points come in small groups; only spheres reaching within the tolerance of a group's box can make
  // one of its points inside or on the surface, so the others are skipped. Exact: a skipped sphere
  // gives d > tolerance for every point of the group. Coherent input (Morton-ordered voxels) prunes
  // most spheres.
  // Groups are fixed blocks of 64 from the start (not from wherever a TBB chunk begins), so which
  // spheres a point is tested against never depends on the thread count. The prune keeps a 1 nm slack
  // so that rounding cannot drop a sphere the full test would have counted.
  constexpr std::size_t kGroup = 64;
  const std::size_t groups = (points.size() + kGroup - 1) / kGroup;
  for_blocks({kBlocking.serial_cutoff / kGroup, kBlocking.grain / kGroup}, groups,
             [&](std::size_t first, std::size_t last) {
               std::vector<double> cx, cy, cz, r;
               for (std::size_t group = first; group < last; ++group) {
                 const std::size_t g = group * kGroup, stop = std::min(points.size(), g + kGroup);
                 double lo[3] = {points.x[g], points.y[g], points.z[g]}, hi[3] = {lo[0], lo[1], lo[2]};
                 for (std::size_t i = g + 1; i < stop; ++i) {
                   const double p[3] = {points.x[i], points.y[i], points.z[i]};
                   for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
                 }
                 cx.clear(), cy.clear(), cz.clear(), r.clear();
                 for (std::size_t j = 0; j < spheres.size(); ++j) {
                   const double c[3] = {spheres.cx[j], spheres.cy[j], spheres.cz[j]};
                   double gap2 = 0.0;  // squared distance from the centre to the group's box
                   for (int a = 0; a < 3; ++a) {
                     const double d = std::max({lo[a] - c[a], 0.0, c[a] - hi[a]});
                     gap2 += d * d;
                   }
                   const double reach = spheres.r[j] + tolerance_m + 1e-9;
                   if (!(gap2 > reach * reach))
                     cx.push_back(c[0]), cy.push_back(c[1]), cz.push_back(c[2]), r.push_back(spheres.r[j]);
                 }
                 const SphereSpans near{cx, cy, cz, r};
                 for (std::size_t i = g; i < stop; ++i) {
                   const double d = distance_to_union(near, points.x[i], points.y[i], points.z[i]);
                   out[i] = d < -tolerance_m   ? SurfaceClass::kInside
                            : d <= tolerance_m ? SurfaceClass::kSurface
                                               : SurfaceClass::kOutside;
                 }
               }
             });
}

Box bounding_box_of_spheres(const SphereSpans& s, double margin_m) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Box box{{inf, inf, inf}, {-inf, -inf, -inf}};
  for (std::size_t j = 0; j < s.size(); ++j) {
    const double c[3] = {s.cx[j], s.cy[j], s.cz[j]};
    for (int a = 0; a < 3; ++a) {
      box.min[a] = std::min(box.min[a], c[a] - s.r[j] - margin_m);
      box.max[a] = std::max(box.max[a], c[a] + s.r[j] + margin_m);
    }
  }
  return box;
}

void sphere_lattice(double cx, double cy, double cz, double r, double spacing_m, std::vector<double>& x,
                    std::vector<double>& y, std::vector<double>& z) {
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  // A sphere's area over a spacing² patch each; at least a few points even for tiny spheres.
  const auto n =
      static_cast<std::size_t>(std::max(4.0, std::ceil(4.0 * std::numbers::pi * r * r / (spacing_m * spacing_m))));
  for (std::size_t k = 0; k < n; ++k) {
    const double h = 1.0 - 2.0 * (static_cast<double>(k) + 0.5) / static_cast<double>(n);  // z in (−1, 1)
    const double ring = std::sqrt(1.0 - h * h), phi = golden_angle * static_cast<double>(k);
    x.push_back(cx + r * ring * std::cos(phi)), y.push_back(cy + r * ring * std::sin(phi)), z.push_back(cz + r * h);
  }
}

void sample_sphere_surfaces(const SphereSpans& s, double spacing_m, std::vector<double>& x, std::vector<double>& y,
                            std::vector<double>& z) {
  std::vector<double> px, py, pz;
  for (std::size_t j = 0; j < s.size(); ++j) {
    px.clear(), py.clear(), pz.clear();
    sphere_lattice(s.cx[j], s.cy[j], s.cz[j], s.r[j], spacing_m, px, py, pz);
    for (std::size_t k = 0; k < px.size(); ++k) {
      bool covered = false;  // strictly inside another sphere: not on the union's surface
      for (std::size_t o = 0; o < s.size() && !covered; ++o) {
        if (o == j) continue;
        const double dx = px[k] - s.cx[o], dy = py[k] - s.cy[o], dz = pz[k] - s.cz[o];
        covered = dx * dx + dy * dy + dz * dz < s.r[o] * s.r[o];
      }
      if (!covered) x.push_back(px[k]), y.push_back(py[k]), z.push_back(pz[k]);
    }
  }
}

}  // namespace contactfuse::kernels
