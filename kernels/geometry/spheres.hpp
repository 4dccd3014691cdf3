// kernels/spheres — batched queries of points against a robot's sphere model (seed Appendix B),
// the geometry every generator shares: the force-torque generator keeps hypotheses near the
// hand (Fig. 4.4), the range generator's virtual contact sensor needs inside / surface / outside
// (Eq. 4.10), the finger and motion generators place hypotheses on link surfaces.
//
//   signed_distance_to_spheres(spheres, points, out)   min over spheres of |p − c| − r
//   classify_against_spheres(spheres, points, tol, out)  inside (d < −tol), surface, outside (d > tol)
//   bounding_box_of_spheres(spheres, margin_m)         axis-aligned box of the spheres, grown by a margin
//   sample_sphere_surfaces(spheres, spacing_m, out)    points on the union's surface, about spacing apart
//                                                      (the reference: src/surface_sampler caches per link)
//
// Spheres are in one frame (the caller has applied forward kinematics) as structure-of-arrays; a
// subset of links is chosen by the caller passing only those spheres. Pure functions over spans: no
// allocation per point, no state, thread-safe; large batches run in the caller's TBB arena.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace contactfuse::kernels {

struct SphereSpans {
  std::span<const double> cx, cy, cz;  ///< centres [m]
  std::span<const double> r;  ///< radii [m], ≥ 0
  std::size_t size() const { return r.size(); }
};

struct PointSpans {
  std::span<const double> x, y, z;  ///< [m]
  std::size_t size() const { return x.size(); }
};

/// The virtual contact sensor's three cases (Eq. 4.10).
enum class SurfaceClass : std::uint8_t { kInside = 0, kSurface = 1, kOutside = 2 };

/// out[i] = min_j (|p_i − c_j| − r_j); +∞ when there are no spheres. Preconditions: equal sizes,
/// out.size() == points.size().
void signed_distance_to_spheres(const SphereSpans& spheres, const PointSpans& points, std::span<double> out);

/// Eq. 4.10 with a band: d < −tolerance inside, d > tolerance outside, else on the surface.
void classify_against_spheres(const SphereSpans& spheres, const PointSpans& points, double tolerance_m,
                              std::span<SurfaceClass> out);

struct Box {
  double min[3], max[3];  ///< [m]; min > max on every axis when empty
  bool empty() const { return min[0] > max[0]; }
};

/// The spheres' axis-aligned bounding box grown by margin_m on every side (the force-torque
/// generator's sampling volume); empty when there are no spheres.
Box bounding_box_of_spheres(const SphereSpans& spheres, double margin_m);

/// Appends the Fibonacci lattice of one sphere's surface, points about spacing_m apart (at least 4).
void sphere_lattice(double cx, double cy, double cz, double r, double spacing_m, std::vector<double>& x,
                    std::vector<double>& y, std::vector<double>& z);

/// Appends points on each sphere's surface, about spacing_m apart (a Fibonacci lattice), keeping only
/// those not inside another sphere of the set: the surface of the union. Precondition: spacing_m > 0.
void sample_sphere_surfaces(const SphereSpans& spheres, double spacing_m, std::vector<double>& x,
                            std::vector<double>& y, std::vector<double>& z);

}  // namespace contactfuse::kernels
