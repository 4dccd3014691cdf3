#include "contactfuse/export/space_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <octomap/ColorOcTree.h>

#include "util/text_format.hpp"

#include "util/atomic_file.hpp"

namespace contactfuse {
namespace {

// Fig. 4.11's ramp: dark green for low likelihood, light green for high.
constexpr VoxelColour kLow{0, 70, 0}, kHigh{190, 255, 150}, kNever{140, 140, 140};

std::uint8_t mix(std::uint8_t a, std::uint8_t b, double t) {
  return static_cast<std::uint8_t>(std::lround(a + (b - a) * t));
}

}  // namespace

VoxelColour likelihood_colour(double h, bool candidate) {
  if (!candidate) return kNever;
  const double t = std::clamp(std::isfinite(h) ? h : 0.0, 0.0, 1.0);
  return {mix(kLow.r, kHigh.r, t), mix(kLow.g, kHigh.g, t), mix(kLow.b, kHigh.b, t)};
}

std::size_t write_space_ply(const HypothesisSpace& space, const std::string& path) {
  const std::vector<HypothesisSpace::FusedVoxel> voxels = space.voxels();
  AtomicFile<OutputError> file(path, "PLY file");  // whole or not at all
  std::ofstream& out = file.stream();
  out << "ply\nformat ascii 1.0\ncomment contactfuse hypothesis space, voxel " << format_number(space.voxel_size_m())
      << " m\nelement vertex " << voxels.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
         "property uchar blue\nproperty float likelihood\nproperty uchar candidate\nend_header\n";
  std::string line;
  for (const auto& v : voxels) {
    const VoxelColour c = likelihood_colour(v.fused_likelihood, v.candidate);
    line.clear();
    line +=
        format_number(v.centre_m.x()) + ' ' + format_number(v.centre_m.y()) + ' ' + format_number(v.centre_m.z()) + ' ';
    line += std::to_string(c.r) + ' ' + std::to_string(c.g) + ' ' + std::to_string(c.b) + ' ';
    line += format_number(v.fused_likelihood) + ' ' + (v.candidate ? "1" : "0") + '\n';
    out << line;
  }
  file.commit();
  return voxels.size();
}

std::size_t write_space_octomap(const HypothesisSpace& space, const std::string& path) {
  const std::vector<HypothesisSpace::FusedVoxel> voxels = space.voxels();
  octomap::ColorOcTree tree(space.voxel_size_m());
  for (const auto& v : voxels) {
    octomap::OcTreeKey key;
    const octomap::point3d p(static_cast<float>(v.centre_m.x()), static_cast<float>(v.centre_m.y()),
                             static_cast<float>(v.centre_m.z()));
    if (!tree.coordToKeyChecked(p, key))
      throw OutputError("cannot write OctoMap file '" + path + "': the voxel at (" + format_number(v.centre_m.x()) +
                        ", " + format_number(v.centre_m.y()) + ", " + format_number(v.centre_m.z()) +
                        ") m lies beyond OctoMap's range of 2^15 voxels from the origin");
    const double occupancy = std::clamp(std::max(v.fused_likelihood, 0.51), 0.51, 0.999);
    tree.setNodeValue(key, octomap::logodds(occupancy), true);
    const VoxelColour c = likelihood_colour(v.fused_likelihood, v.candidate);
    tree.setNodeColor(key, c.r, c.g, c.b);
  }
  if (tree.getRoot() != nullptr)
    tree.updateInnerOccupancy();  // an empty space has no root: OctoMap would dereference it
  AtomicFile<OutputError> file(path, "OctoMap file");  // whole or not at all
  if (!tree.write(file.partial())) throw OutputError("cannot write OctoMap file '" + path + "'");
  file.commit();
  return voxels.size();
}

}  // namespace contactfuse
