// contactfuse::sim alone: the simulated sensors' noise streams are reproducible from the run seed.
#include <contactfuse/sim/noise.hpp>

#include <cstdio>

int main() {
  contactfuse::NoiseStream a(7, contactfuse::stream_key("box", 3, "force_torque"));
  contactfuse::NoiseStream b(7, contactfuse::stream_key("box", 3, "force_torque"));
  contactfuse::NoiseStream c(7, contactfuse::stream_key("box", 4, "force_torque"));
  const double x = a.gaussian(0.05), y = b.gaussian(0.05), z = c.gaussian(0.05);
  std::printf("sim: %.6f %.6f %.6f\n", x, y, z);
  return x == y && x != z ? 0 : 1;
}
