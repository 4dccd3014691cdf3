// `contactfuse robot DIR`: loads a robot description and prints what it found.
#pragma once

namespace contactfuse::cli {

/// argv[0] is "robot". Exit status: 0 loaded, 2 usage error or a file that cannot be used.
int robot_command(int argc, char** argv);

}  // namespace contactfuse::cli
