// PCL writes its warnings and errors (ICP's "Not enough correspondences found", the PCD reader's) to
// stderr bare: no log line, no source, and one line a frame in a long run. contactfuse says what
// matters in its own messages, so PCL's console is told to print nothing, once per process, by each
// component that calls into PCL before it does. The setting is PCL's own and process-wide
// (docs/robot.md). Thread-safety: any thread, any number of times (std::call_once).
#pragma once

namespace contactfuse {

void silence_pcl_console();

}  // namespace contactfuse
