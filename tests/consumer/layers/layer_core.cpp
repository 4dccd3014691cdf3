// contactfuse::core alone: two sources fused into one contact (Eq. 4.14 with two regular clouds).
#include <contactfuse/core/integrator.hpp>

#include <cstdio>

int main() {
  contactfuse::IntegratorConfig config;
  config.threads = 2;
  contactfuse::Integrator integrator(config);
  integrator.declare_sources({"tactile", "force_torque"});
  contactfuse::HypothesisCloud cloud;
  cloud.source = "force_torque";
  cloud.t_s = 0.25;
  cloud.push_back(0.42, 0.10, 0.30, 0.5, 0, 0, -4);
  if (integrator.add_cloud(cloud)) return 1;  // tactile has not reported yet
  cloud.source = "tactile";
  cloud.t_s = 0.26;
  const auto frame = integrator.add_cloud(cloud);
  if (!frame || frame->contacts.size() != 1) return 1;
  std::printf("core: contact of mass %.2f from %zu sources\n", frame->contacts[0].mass,
              frame->contacts[0].sources.size());
  return frame->contacts[0].mass == 0.75 && frame->contacts[0].sources.size() == 2 ? 0 : 1;
}
