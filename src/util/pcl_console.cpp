#include "util/pcl_console.hpp"

#include <mutex>

#include <pcl/console/print.h>

namespace contactfuse {

void silence_pcl_console() {
  static std::once_flag once;
  std::call_once(once, [] { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); });
}

}  // namespace contactfuse
