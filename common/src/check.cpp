#include "softbench/common/check.h"

#include <cstdio>
#include <cstdlib>

namespace sb {

void CheckFailed(const char* expr, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "softbench internal error: SB_CHECK(%s) failed at %s:%d%s%s\n", expr, file, line,
               msg.empty() ? "" : ": ", msg.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace sb
