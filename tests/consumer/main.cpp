// The embedding example of docs/usage.md (C++ API), built against the installed package: prints the fused contact.
#include <contactfuse/contactfuse.hpp>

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
  const auto& c = frame->contacts[0];
  std::printf("contact at %.4f %.4f %.4f, mass %.2f, %zu sources\n", c.position_m.x(), c.position_m.y(),
              c.position_m.z(), c.mass, c.sources.size());
  return c.mass == 0.75 && c.sources.size() == 2 ? 0 : 1;
}
