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
    // Structure first; the full validation loads one scenario per cell (milliseconds each
    // under ASan), so it runs only on small plans: a legal 10^4-cell sweep is slow by design,
    // not a hang. The cell bound itself (kMaxSweepCells) is checked by the structural parse.
    const sb::bench::SweepSpec s = sb::bench::ParseSweep(text, "fuzz.yaml", {}, false);
    if (sb::bench::CountCells(s) > 64) return 0;
    (void)sb::bench::MakePlan(sb::bench::ParseSweep(text, "fuzz.yaml"));
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
