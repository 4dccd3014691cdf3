// The hypothesis space as PLY and OctoMap files, read back.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>

#include "contactfuse/export/space_export.hpp"
#include "test_util.hpp"

namespace contactfuse {
namespace {

using test::cloud;

HypothesisSpace sample_space() {
  HypothesisSpace space(0.01);
  space.add_cloud(cloud("tactile", 0, {{0.005, 0.005, 0.005, 0.9}, {0.015, 0.005, 0.005, 0.2}, {-0.5, 0.2, 1.0, 0.4}}));
  space.add_cloud(cloud("sim", 0, {{0.3, 0.3, 0.3, 0.7}}, HypothesisType::kSupport));
  return space;
}

TEST(SpaceExport, ColoursFollowTheLikelihoodAndCandidacy) {
  const VoxelColour low = likelihood_colour(0.0, true), high = likelihood_colour(1.0, true),
                    mid = likelihood_colour(0.5, true);
  EXPECT_LT(low.g, high.g);
  EXPECT_LT(low.r, mid.r);
  EXPECT_LT(mid.r, high.r);
  const VoxelColour never = likelihood_colour(0.9, false);
  EXPECT_EQ(never.r, never.g) << "non-candidates are grey";
  const VoxelColour clamped = likelihood_colour(7.0, true);
  EXPECT_EQ(clamped.g, high.g);
}

TEST(SpaceExport, PlyHasOneVertexPerLiveVoxelWithItsLikelihood) {
  const HypothesisSpace space = sample_space();
  const std::string path = (std::filesystem::temp_directory_path() / "contactfuse_space.ply").string();
  ASSERT_EQ(write_space_ply(space, path), 4u);
  std::ifstream in(path);
  std::string line;
  std::size_t vertices = 0;
  while (std::getline(in, line) && line != "end_header")
    if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
  ASSERT_EQ(vertices, 4u);
  std::size_t read = 0, candidates = 0;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    double x, y, z, h;
    int r, g, b, candidate;
    ASSERT_TRUE(f >> x >> y >> z >> r >> g >> b >> h >> candidate) << line;
    const auto v = space.voxel_at({x, y, z});
    ASSERT_TRUE(v) << "a vertex at a voxel centre: " << line;
    EXPECT_EQ(h, v->fused_likelihood);
    EXPECT_EQ(candidate == 1, v->candidate);
    const VoxelColour c = likelihood_colour(h, candidate == 1);
    EXPECT_EQ(r, c.r);
    EXPECT_EQ(g, c.g);
    EXPECT_EQ(b, c.b);
    candidates += candidate;
    ++read;
  }
  EXPECT_EQ(read, 4u);
  EXPECT_EQ(candidates, 3u) << "the support-only voxel is no candidate";
  EXPECT_THROW(write_space_ply(space, "/nonexistent/dir/x.ply"), OutputError);
}

TEST(SpaceExport, OctomapFileReadsBackAsAColorOcTreeOnTheSameGrid) {
  const HypothesisSpace space = sample_space();
  const std::string path = (std::filesystem::temp_directory_path() / "contactfuse_space.ot").string();
  ASSERT_EQ(write_space_octomap(space, path), 4u);
  std::unique_ptr<octomap::AbstractOcTree> read(octomap::AbstractOcTree::read(path));
  ASSERT_TRUE(read);
  auto* tree = dynamic_cast<octomap::ColorOcTree*>(read.get());
  ASSERT_NE(tree, nullptr) << "a ColorOcTree, not " << read->getTreeType();
  EXPECT_DOUBLE_EQ(tree->getResolution(), 0.01);
  for (const auto& v : space.voxels()) {
    const octomap::ColorOcTreeNode* node = tree->search(v.centre_m.x(), v.centre_m.y(), v.centre_m.z());
    ASSERT_NE(node, nullptr);
    EXPECT_TRUE(tree->isNodeOccupied(node)) << "every hypothesis shows in octovis";
    const VoxelColour c = likelihood_colour(v.fused_likelihood, v.candidate);
    EXPECT_EQ(node->getColor(), octomap::ColorOcTreeNode::Color(c.r, c.g, c.b));
  }
  EXPECT_EQ(tree->search(0.5, 0.5, 0.5), nullptr) << "no voxel where the space has none";
  HypothesisSpace far(0.005);
  far.add_cloud(cloud("a", 0, {{300.0, 0, 0, 0.5}}));  // 60000 voxels out: beyond OctoMap's 2^15
  EXPECT_THROW(write_space_octomap(far, path), OutputError);
  // An empty space (a configuration that saw nothing) is an empty tree, not a crash in OctoMap.
  ASSERT_EQ(write_space_octomap(HypothesisSpace(0.005), path), 0u);
  std::unique_ptr<octomap::AbstractOcTree> empty(octomap::AbstractOcTree::read(path));
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->size(), 0u);
}

}  // namespace
}  // namespace contactfuse
