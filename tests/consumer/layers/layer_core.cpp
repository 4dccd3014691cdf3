// contactfuse::core alone: the hypothesis space and condensation without the integrator (tests/consumer
// has the integrator): two separate patches of voxels condense into two contacts, heavier first.
#include <contactfuse/core/condensation.hpp>
#include <contactfuse/core/hypothesis_space.hpp>

#include <cstdio>

int main() {
  contactfuse::HypothesisSpace space(0.005);
  contactfuse::HypothesisCloud cloud;
  cloud.source = "tactile";
  for (int i = 0; i < 3; ++i) cloud.push_back(0.10 + 0.005 * i, 0.0, 0.0, 0.8);  // three voxels in a row
  cloud.push_back(0.30, 0.0, 0.0, 0.6);  // one, 20 cm away
  space.add_cloud(cloud);
  const std::vector<contactfuse::Contact> contacts = contactfuse::condense(space, contactfuse::CondensationConfig{});
  std::printf("core: %zu voxels, %zu contacts\n", space.voxel_count(), contacts.size());
  return space.voxel_count() == 4 && contacts.size() == 2 && contacts[0].voxels == 3 ? 0 : 1;
}
