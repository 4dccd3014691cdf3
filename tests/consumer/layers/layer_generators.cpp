// contactfuse::generators alone: the samples a null box takes (§4.2.1).
#include <contactfuse/generators/surface_generators.hpp>

#include <cstdio>

int main() {
  const std::vector<contactfuse::NullBox> boxes{{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.02, 0.02, 0.02)}};
  const std::size_t fine = contactfuse::null_box_samples(boxes, 0.005),
                    coarse = contactfuse::null_box_samples(boxes, 0.01);
  std::printf("generators: a 2 cm null box takes %zu samples at 5 mm, %zu at 1 cm\n", fine, coarse);
  return fine > coarse && coarse > 0 ? 0 : 1;
}
