// The `posh` command-line tool: dispatches to one subcommand.
#include <cstring>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "Commands.h"

namespace {

struct Subcommand {
  const char* name;
  const char* summary;
  int (*run)(const posh::apps::Args&);
};

const Subcommand kSubcommands[] = {
    {"scene", "validate, generate and draw scene files", posh::apps::sceneCommand},
    {"plan", "plan once at t = 0 with a planner chosen by name", posh::apps::planCommand},
    {"run", "one online episode among moving obstacles, with metrics", posh::apps::runCommand},
    {"bench", "Monte-Carlo benchmark: the paper's tables, JSON, OMPL log",
     posh::apps::benchCommand},
    {"params", "the graph planners' parameters (--markdown: the README table)",
     posh::apps::paramsCommand},
};

void printUsage(std::ostream& os) {
  os << "usage: posh <command> [args...]\n\ncommands:\n";
  for (const auto& c : kSubcommands) os << "  " << c.name << "  " << c.summary << "\n";
  os << "\n`posh <command> --help` describes a command.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    printUsage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  posh::apps::Args args(argv + 2, argv + argc);
  for (const auto& c : kSubcommands) {
    if (name == c.name) {
      try {
        return c.run(args);
      } catch (const std::exception& e) {
        std::cerr << "posh " << name << ": error: " << e.what() << "\n";
        return 1;
      }
    }
  }
  std::cerr << "posh: unknown command '" << name << "'\n";
  printUsage(std::cerr);
  return 2;
}
