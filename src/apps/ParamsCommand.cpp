// posh params [--markdown]: the graph planners' parameters from their table
// (posh/graph/PlannerParameters.h), as text or as the README's Markdown table.
#include <iomanip>
#include <iostream>

#include "CliUtil.h"
#include "Commands.h"
#include "posh/graph/PlannerParameters.h"

namespace posh::apps {

namespace {

const char* kUsage =
    "usage: posh params [--markdown]\n"
    "  The parameters of the graph planners (POSH, GPMP2, GPMPGraph): name, type, default,\n"
    "  accepted range and meaning. Set them with `--set key=value` (plan, run, bench), in\n"
    "  config/bench.yaml, or through OMPL's params().setParam.\n"
    "  --markdown  the README's parameter table\n";

}  // namespace

int paramsCommand(const Args& args) {
  bool markdown = false;
  try {
    ArgParser()
        .flag("--help", [] { throw HelpRequested{}; })
        .flag("--markdown", markdown)
        .positional([](const std::string& a) {
          if (a == "-h") throw HelpRequested{};
          throw UsageError("unexpected argument '" + a + "'");
        })
        .parse(args);
  } catch (const HelpRequested&) {
    std::cout << kUsage;
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "posh params: " << e.what() << "\n" << kUsage;
    return 2;
  }
  if (markdown) {
    std::cout << graph::plannerParametersMarkdown();
    return 0;
  }
  for (const auto& p : graph::plannerParameters()) {
    const std::string def = p.defaultValue();
    std::cout << std::left << std::setw(30) << p.name() << std::setw(8) << p.typeName()
              << " default " << (def.empty() ? "(empty)" : def) << ", range " << p.rangeText()
              << (p.plannersText().empty() ? std::string() : " [" + p.plannersText() + "]")
              << "\n    " << p.description() << "\n";
  }
  return 0;
}

}  // namespace posh::apps
