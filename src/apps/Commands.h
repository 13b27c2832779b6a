#pragma once
// Subcommands of the `posh` tool. Each takes the arguments after its name and returns the
// process exit code: 0 success, 1 runtime failure, 2 invalid input (bad file, bad option).

#include <string>
#include <vector>

namespace posh::apps {

using Args = std::vector<std::string>;

int sceneCommand(const Args& args);         // posh scene validate|forest|draw ...
int planCommand(const Args& args);          // posh plan SCENE --planner NAME ...
int runCommand(const Args& args);           // posh run SCENE --planner NAME ...
int benchCommand(const Args& args);         // posh bench [--scenes ...] [--planners ...] ...
int importTracksCommand(const Args& args);  // posh scene import-tracks FILE ...
int paramsCommand(const Args& args);        // posh params [--markdown]

}  // namespace posh::apps
