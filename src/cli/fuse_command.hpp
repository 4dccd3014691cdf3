// `contactfuse fuse`: option parsing and help for the fuse verb (the work is in fuse_stream).
#pragma once

namespace contactfuse::cli {

/// argv[0] is "fuse". Returns the process exit status: 0 all records accepted, 1 some rejected,
/// 2 usage or I/O error (main() adds 3 for an internal error).
int fuse_command(int argc, char** argv);

extern const char* const kFuseHelp;

}  // namespace contactfuse::cli
