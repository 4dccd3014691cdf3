// The C API's add-cloud call with clouds made of the input's bytes: sizes, times, types, NaN and
// huge coordinates, likelihoods outside [0, 1], missing forces, detaches and frames taken.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "contactfuse/contactfuse.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  cf_config config;
  cf_config_default(&config);
  config.threads = 1;
  config.tracking = size > 0 && (data[0] & 1);
  cf_integrator* fuser = nullptr;
  if (cf_integrator_create(&config, &fuser) != CF_OK) return 0;
  static const char* const names[] = {"a", "b", "c"};
  if (size > 1 && (data[1] & 1)) (void)cf_declare_sources(fuser, names, 2);
  std::size_t at = 2;
  const auto take = [&](void* out, std::size_t n) {
    if (at + n > size) return false;
    std::memcpy(out, data + at, n);
    at += n;
    return true;
  };
  for (int step = 0; step < 16; ++step) {
    std::uint8_t op = 0, n = 0;
    double t = 0;
    if (!take(&op, 1) || !take(&n, 1) || !take(&t, 8)) break;
    if (op % 8 == 7) {
      (void)cf_detach(fuser, names[op % 3], t);
      continue;
    }
    std::vector<double> v(7 * static_cast<std::size_t>(n), 0.0);
    for (double& d : v)
      if (!take(&d, 8)) break;
    const std::size_t k = n;
    cf_cloud cloud{names[op % 3],
                   t,
                   static_cast<cf_hypothesis_type>(op % 4),
                   (op >> 3) & 1,
                   k,
                   v.data(),
                   v.data() + k,
                   v.data() + 2 * k,
                   v.data() + 3 * k,
                   nullptr,
                   nullptr,
                   nullptr};
    if (op & 0x40) cloud.fx_n = v.data() + 4 * k, cloud.fy_n = v.data() + 5 * k, cloud.fz_n = v.data() + 6 * k;
    int ready = 0;
    if (cf_add_cloud(fuser, &cloud, &ready) == CF_OK && ready) {
      const char* json = nullptr;
      std::size_t length = 0;
      (void)cf_frame_json(fuser, config.tracking, &json, &length);
      (void)cf_take_frame(fuser);
    }
  }
  cf_integrator_destroy(fuser);
  return 0;
}
