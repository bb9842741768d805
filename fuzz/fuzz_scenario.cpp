// libFuzzer target: the scenario loader (ParseScenario with --set overrides).
// Input = scenario YAML text; lines "#set key.path=value" (YAML comments, so the text still
// parses as a scenario) are also applied as overrides. Contract under test: every input
// either loads or throws std::invalid_argument — any other exception, crash, sanitizer report
// or hang is a bug — and a loaded scenario's resolved YAML loads back to the same scenario.
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "softbench/bench/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return -1;  // scenarios are small; longer inputs only slow the search
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<sb::bench::Override> overrides;
  std::istringstream lines(text);
  std::string line;
  try {
    while (std::getline(lines, line))
      if (line.rfind("#set ", 0) == 0) overrides.push_back(sb::bench::ParseOverride(line.substr(5)));
  } catch (const std::invalid_argument&) {
    return 0;
  }
  sb::bench::Scenario s;
  try {
    s = sb::bench::ParseScenario(text, "fuzz.yaml", overrides);
  } catch (const std::invalid_argument&) {
    return 0;  // the documented way to reject input
  }
  // Round trip: what `resolve` writes must load back to the identical scenario.
  const std::string resolved = sb::bench::ToYaml(s);
  sb::bench::Scenario again;
  try {
    again = sb::bench::ParseScenario(resolved, "resolved.yaml");
  } catch (const std::invalid_argument& e) {
    std::cerr << "resolved YAML of a valid scenario does not load: " << e.what() << "\n" << resolved;
    std::abort();
  }
  if (!(again == s)) {
    std::cerr << "resolved YAML does not round-trip:\n" << resolved;
    std::abort();
  }
  return 0;
}
