#include "spheres.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "parallel.hpp"

namespace contactfuse::kernels {
namespace {

constexpr Blocking kBlocking{8192, 2048};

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
    for (std::size_t i = begin; i < end; ++i) out[i] = distance_to_union(spheres, points.x[i], points.y[i], points.z[i]);
  });
}

void classify_against_spheres(const SphereSpans& spheres, const PointSpans& points, double tolerance_m,
                              std::span<SurfaceClass> out) {
  for_blocks(kBlocking, points.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const double d = distance_to_union(spheres, points.x[i], points.y[i], points.z[i]);
      out[i] = d < -tolerance_m ? SurfaceClass::kInside : d > tolerance_m ? SurfaceClass::kOutside : SurfaceClass::kSurface;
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

void sample_sphere_surfaces(const SphereSpans& s, double spacing_m, std::vector<double>& x, std::vector<double>& y,
                            std::vector<double>& z) {
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (std::size_t j = 0; j < s.size(); ++j) {
    const double r = s.r[j];
    // A sphere's area over a spacing² patch each; at least a few points even for tiny spheres.
    const auto n = static_cast<std::size_t>(std::max(4.0, std::ceil(4.0 * std::numbers::pi * r * r / (spacing_m * spacing_m))));
    for (std::size_t k = 0; k < n; ++k) {
      const double h = 1.0 - 2.0 * (static_cast<double>(k) + 0.5) / static_cast<double>(n);  // z in (−1, 1)
      const double ring = std::sqrt(1.0 - h * h), phi = golden_angle * static_cast<double>(k);
      const double px = s.cx[j] + r * ring * std::cos(phi), py = s.cy[j] + r * ring * std::sin(phi), pz = s.cz[j] + r * h;
      bool covered = false;  // strictly inside another sphere: not on the union's surface
      for (std::size_t o = 0; o < s.size() && !covered; ++o) {
        if (o == j) continue;
        const double dx = px - s.cx[o], dy = py - s.cy[o], dz = pz - s.cz[o];
        covered = dx * dx + dy * dy + dz * dz < s.r[o] * s.r[o];
      }
      if (!covered) x.push_back(px), y.push_back(py), z.push_back(pz);
    }
  }
}

}  // namespace contactfuse::kernels
