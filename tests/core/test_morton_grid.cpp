// The Morton voxel grid against a std::unordered_map reference, and its point and centre rules.
#include <random>
#include <unordered_map>

#include <gtest/gtest.h>

#include "core/morton_grid.hpp"

namespace contactfuse {
namespace {

TEST(MortonGrid, PointAndCentreRulesAreTheVoxelRule) {
  const MortonGrid grid(0.005);
  std::uint64_t code = 0;
  ASSERT_TRUE(grid.code_of({0.0049, -0.0001, 0.0125}, code));
  EXPECT_EQ(kernels::decode_morton(code), (kernels::VoxelIndex{0, -1, 2}));
  EXPECT_TRUE(grid.centre(code).isApprox(Eigen::Vector3d(0.0025, -0.0025, 0.0125), 1e-15));
  EXPECT_FALSE(grid.code_of({std::nan(""), 0, 0}, code));
  EXPECT_FALSE(grid.code_of({1e9, 0, 0}, code)) << "off the 21-bit grid";
  EXPECT_EQ(grid.find(Eigen::Vector3d(0, 0, 0)), kernels::kNoSlot);
}

TEST(MortonGrid, AppendFindAndCompactAgreeWithAHashMap) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> k(-300, 300);
  MortonGrid grid(0.01);
  std::unordered_map<std::uint64_t, std::uint32_t> reference;
  reference.reserve(20000);
  for (int round = 0; round < 5; ++round) {
    std::vector<std::uint64_t> fresh;
    for (int i = 0; i < 3000; ++i) {
      const std::uint64_t code = kernels::encode_morton(k(rng), k(rng), k(rng) / 30);
      if (grid.find(code) == kernels::kNoSlot && !reference.count(code)) {
        fresh.push_back(code);
        reference[code] = kernels::kNoSlot;  // placeholder: slot assigned below
      }
    }
    const std::size_t before = grid.size();
    grid.reserve(before + fresh.size());
    for (const std::uint64_t code : fresh) reference[code] = grid.append(code);
    ASSERT_EQ(grid.size(), reference.size());
    for (const auto& [code, slot] : reference) {
      ASSERT_EQ(grid.find(code), slot);
      ASSERT_EQ(grid.codes()[slot], code);
    }
    // Keep every other slot: renumbered densely, in order.
    std::vector<std::uint32_t> keep;
    for (std::uint32_t s = 0; s < grid.size(); s += 2) keep.push_back(s);
    std::vector<std::uint64_t> kept_codes;
    for (const auto s : keep) kept_codes.push_back(grid.codes()[s]);
    grid.compact(keep);
    ASSERT_EQ(grid.size(), keep.size());
    reference.clear();
    for (std::size_t j = 0; j < kept_codes.size(); ++j) reference[kept_codes[j]] = static_cast<std::uint32_t>(j);
    for (const auto& [code, slot] : reference) ASSERT_EQ(grid.find(code), slot);
  }
  const std::uint64_t absent = kernels::encode_morton(400, 400, 400);
  EXPECT_EQ(grid.find(absent), kernels::kNoSlot);
}

TEST(MortonGrid, AssignBuildsSlotsInTheGivenOrderAndClearEmpties) {
  MortonGrid grid(1.0);
  const std::vector<std::uint64_t> codes{kernels::encode_morton(3, 0, 0), kernels::encode_morton(-1, 2, 0),
                                         kernels::encode_morton(0, 0, -5)};
  grid.assign(codes);
  ASSERT_EQ(grid.size(), 3u);
  for (std::uint32_t i = 0; i < 3; ++i) EXPECT_EQ(grid.find(codes[i]), i);
  EXPECT_EQ(grid.find(Eigen::Vector3d(-0.5, 2.5, 0.5)), 1u);
  grid.clear();
  EXPECT_TRUE(grid.empty());
  EXPECT_EQ(grid.find(codes[0]), kernels::kNoSlot);
}

}  // namespace
}  // namespace contactfuse
