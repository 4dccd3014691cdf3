// Checks a hypothesis cloud before it touches the space: sizes, type, finite values, likelihood in
// [0, 1], force bounds. The coordinates' range is checked by voxelization (kernels/voxelize).
#pragma once

#include "contactfuse/core/types.hpp"

namespace contactfuse {

/// Throws InputError naming the first offending point (the smallest index, whatever the schedule).
void validate_cloud(const HypothesisCloudView& cloud);

}  // namespace contactfuse
