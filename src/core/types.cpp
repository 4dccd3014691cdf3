#include "contactfuse/core/types.hpp"

#include "contactfuse/core/condensation.hpp"
#include "util/enum_table.hpp"

namespace contactfuse {
namespace {

constexpr EnumName<HypothesisType> kHypothesisTypeNames[] = {
    {HypothesisType::kRegular, "regular"}, {HypothesisType::kSupport, "support"}, {HypothesisType::kNull, "null"}};
constexpr EnumName<ContactEventType> kContactEventNames[] = {
    {ContactEventType::kStarted, "started"}, {ContactEventType::kMoved, "moved"}, {ContactEventType::kEnded, "ended"}};
constexpr EnumName<CondensationMethod> kCondensationMethodNames[] = {{CondensationMethod::kCluster, "cluster"},
                                                                     {CondensationMethod::kCentroid, "centroid"},
                                                                     {CondensationMethod::kThreshold, "threshold"}};

}  // namespace

const char* to_string(HypothesisType type) { return name_of(kHypothesisTypeNames, type); }
bool parse_hypothesis_type(const std::string& text, HypothesisType& out) {
  return value_of(kHypothesisTypeNames, text, out);
}
const char* to_string(ContactEventType type) { return name_of(kContactEventNames, type); }
const char* to_string(CondensationMethod method) { return name_of(kCondensationMethodNames, method); }
bool parse_condensation_method(const std::string& text, CondensationMethod& out) {
  return value_of(kCondensationMethodNames, text, out);
}

void HypothesisCloud::reserve(std::size_t n) { x_m.reserve(n), y_m.reserve(n), z_m.reserve(n), likelihood.reserve(n); }

void HypothesisCloud::push_back(double x, double y, double z, double p) {
  x_m.push_back(x), y_m.push_back(y), z_m.push_back(z), likelihood.push_back(p);
}

void HypothesisCloud::push_back(double x, double y, double z, double p, double fx, double fy, double fz) {
  push_back(x, y, z, p);
  fx_n.push_back(fx), fy_n.push_back(fy), fz_n.push_back(fz);
}

double default_threshold(CondensationMethod method) {
  return method == CondensationMethod::kThreshold ? 0.6 : 0.1;  // seed §4.6.2
}

}  // namespace contactfuse
