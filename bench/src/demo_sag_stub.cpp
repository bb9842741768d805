#include <iostream>

#include "softbench/bench/demo_sag.h"

namespace sb::bench {
int RunDemoSag(const DemoSagOptions&) {
  std::cerr << "softbench demo sag: the engine (softbench::sim) is not built yet\n";
  return 2;
}
}  // namespace sb::bench
