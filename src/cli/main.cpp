// contactfuse — command-line entry: dispatches to a verb.
#include <csignal>
#include <cstring>
#include <iostream>

#include "cli/fuse_command.hpp"
#include "cli/generate_command.hpp"
#include "cli/robot_command.hpp"

namespace {

constexpr const char* kHelp = R"(usage: contactfuse VERB [options]

contactfuse tells a robot where it is being touched: it fuses clouds of contact hypotheses from
every cue the robot has into one voxel hypothesis space and condenses it into contacts.

verbs:
  fuse INPUT [-o OUTPUT]   fuse JSON Lines hypothesis clouds into frames of contacts
                           (contactfuse fuse --help for options and formats)
  generate LOG --robot DIR turn a sensor log into hypothesis clouds (fuse's input)
  run LOG --robot DIR      generate and fuse in one process: frames of contacts
                           (contactfuse generate --help for both, the sensor log and the config)
  robot DIR                load a robot description (URDF, sphere model, sensors) and summarise it
                           (contactfuse robot --help)

  -h, --help               this text
  --version                print the version
)";

}  // namespace

int main(int argc, char** argv) {
  std::ios::sync_with_stdio(false);
  // A closed output pipe is a write error the fuse loop reports (exit 2), not a silent death.
  std::signal(SIGPIPE, SIG_IGN);
  if (argc < 2) {
    std::cerr << kHelp;
    return 2;
  }
  const char* verb = argv[1];
  if (std::strcmp(verb, "-h") == 0 || std::strcmp(verb, "--help") == 0 || std::strcmp(verb, "help") == 0) {
    std::cout << kHelp;
    return 0;
  }
  if (std::strcmp(verb, "--version") == 0) {
    std::cout << "contactfuse " << CONTACTFUSE_VERSION << '\n';
    return 0;
  }
  try {
    if (std::strcmp(verb, "fuse") == 0) return contactfuse::cli::fuse_command(argc - 1, argv + 1);
    if (std::strcmp(verb, "generate") == 0 || std::strcmp(verb, "run") == 0)
      return contactfuse::cli::generate_command(argc - 1, argv + 1);
    if (std::strcmp(verb, "robot") == 0) return contactfuse::cli::robot_command(argc - 1, argv + 1);
  } catch (const std::exception& e) {
    // Bad input is handled per record; this is for what is left (out of memory, a broken invariant).
    std::cerr << "contactfuse: internal error: " << e.what() << '\n';
    return 3;
  }
  std::cerr << "contactfuse: unknown verb '" << verb << "'\n" << kHelp;
  return 2;
}
