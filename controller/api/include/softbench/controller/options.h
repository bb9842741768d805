#pragma once
/// How a controller lists the options it accepts under a scenario's `controller.options`
/// (the bench's registry shows them, the parser checks keys and ranges, the resolved
/// scenario states every default).
#include <string>

namespace sb::ctrl {

/// One option a controller accepts (a YAML scalar under `controller.options`).
struct OptionInfo {
  std::string key;
  std::string default_value;  ///< scalar text of the default
  std::string help;           ///< one line, with the unit
  /// Numeric range, inclusive; lo > hi = not numeric (a word from the help's list).
  double lo = 0, hi = -1;
};

}  // namespace sb::ctrl
