// libFuzzer target: the sweep loader (ParseSweep from text, scenario loads included, so each
// cell's override set goes through the scenario validation too).
// Contract: loads or throws std::invalid_argument; nothing else escapes, no crash, no hang.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "softbench/bench/sweep.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return -1;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const sb::bench::SweepSpec s = sb::bench::ParseSweep(text, "fuzz.yaml");
    (void)sb::bench::MakePlan(s);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
