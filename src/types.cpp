#include "contactfuse/types.hpp"

#include "contactfuse/condensation.hpp"

namespace contactfuse {

const char* to_string(HypothesisType type) {
  switch (type) {
    case HypothesisType::kRegular: return "regular";
    case HypothesisType::kSupport: return "support";
    case HypothesisType::kNull: return "null";
  }
  return "?";
}

bool parse_hypothesis_type(const std::string& text, HypothesisType& out) {
  if (text == "regular") return out = HypothesisType::kRegular, true;
  if (text == "support") return out = HypothesisType::kSupport, true;
  if (text == "null") return out = HypothesisType::kNull, true;
  return false;
}

void HypothesisCloud::reserve(std::size_t n) {
  x_m.reserve(n), y_m.reserve(n), z_m.reserve(n), likelihood.reserve(n);
}

void HypothesisCloud::push_back(double x, double y, double z, double p) {
  x_m.push_back(x), y_m.push_back(y), z_m.push_back(z), likelihood.push_back(p);
}

void HypothesisCloud::push_back(double x, double y, double z, double p, double fx, double fy, double fz) {
  push_back(x, y, z, p);
  fx_n.push_back(fx), fy_n.push_back(fy), fz_n.push_back(fz);
}

const char* to_string(CondensationMethod method) {
  switch (method) {
    case CondensationMethod::kCluster: return "cluster";
    case CondensationMethod::kCentroid: return "centroid";
    case CondensationMethod::kThreshold: return "threshold";
  }
  return "?";
}

bool parse_condensation_method(const std::string& text, CondensationMethod& out) {
  if (text == "cluster") return out = CondensationMethod::kCluster, true;
  if (text == "centroid") return out = CondensationMethod::kCentroid, true;
  if (text == "threshold") return out = CondensationMethod::kThreshold, true;
  return false;
}

double default_threshold(CondensationMethod method) {
  return method == CondensationMethod::kThreshold ? 0.6 : 0.1;  // seed §4.6.2
}

}  // namespace contactfuse
