#pragma once
/// `softbench demo sag`: the engine's sag study over every object kind, as a stiffness-vs-sag
/// table (sag.md, sag.csv) — the README's main job until the episode suite runs.
#include <string>

namespace sb::bench {

struct DemoSagOptions {
  std::string out_dir = "results/demo_sag";
  int values = 5;            ///< stiffness values per object, log-spaced over two decades
  bool quick = false;        ///< fewer objects and values (smoke test)
};

/// Prints the table to stdout and writes sag.md / sag.csv. Returns the process exit code
/// (non-zero when a simulation diverged or the engine is not built).
int RunDemoSag(const DemoSagOptions& options);

}  // namespace sb::bench
