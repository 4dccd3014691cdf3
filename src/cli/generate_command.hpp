// `contactfuse generate` and `contactfuse run`: option parsing and help (the work is in generate_stream).
#pragma once

namespace contactfuse::cli {

/// argv[0] is "generate" or "run". Returns the exit status: 0 every record accepted and every
/// generator run succeeded, 1 some rejected or failed, 2 usage, model or I/O error.
int generate_command(int argc, char** argv);

}  // namespace contactfuse::cli
