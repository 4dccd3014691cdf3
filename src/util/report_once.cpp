#include "util/report_once.hpp"

namespace contactfuse {

std::vector<std::string> ReportOnce::filter(const std::vector<std::string>& report) {
  std::vector<std::string> fresh;
  for (const std::string& line : report) {
    if (full_ || seen_.count(line)) continue;
    if (seen_.size() == kMaxRemembered) {
      fresh.push_back("more than " + std::to_string(kMaxRemembered) +
                      " different warnings: further ones are not listed");
      full_ = true;
      continue;
    }
    seen_.insert(line);
    fresh.push_back(line);
  }
  return fresh;
}

}  // namespace contactfuse
