#pragma once
/// Option tables of the baseline controllers. Each controller lists its options once
/// (key, default text, help, range) and parses a `controller.options` map against that list,
/// so the bench's registry and the parser cannot disagree on names or defaults.
#include <map>
#include <string>
#include <vector>

#include "softbench/controller/options.h"

namespace sb::ctrl {


/// Shortest text that reads back as exactly `v` ("0.5", "1e-04" style for small values).
std::string FormatOptionNumber(double v);

/// Throws "controller.options.<key> = <text>: must be a number in [lo, hi]" unless v is
/// finite and within info's range.
void CheckOptionRange(const OptionInfo& info, double v, const std::string& text);

/// Reads a `controller.options` map against a controller's option list. Every error is a
/// std::invalid_argument "controller.options.<key> = <value>: <expected>".
class OptionReader {
 public:
  /// Throws for a key that is not in `infos` (the message lists the known keys).
  OptionReader(const std::map<std::string, std::string>& kv, std::vector<OptionInfo> infos);

  /// Sets *out to the value of `key` if it was given (a number within the listed range);
  /// leaves the default in *out otherwise.
  void Number(const std::string& key, double* out) const;
  /// As Number, and the value must be a whole number.
  void Integer(const std::string& key, int* out) const;
  /// As Number for a word that must be one of `choices`.
  void Choice(const std::string& key, const std::vector<std::string>& choices, std::string* out) const;

 private:
  const OptionInfo& Info(const std::string& key) const;  // SB_CHECK: a key the caller listed
  const std::map<std::string, std::string>& kv_;
  std::vector<OptionInfo> infos_;
};

/// A numeric option stored in a `double` member of an options struct O: one table per
/// controller gives the registry list, the parser and the constructor's check.
template <class O>
struct NumberField {
  const char* key;
  double O::*member;
  const char* help;  ///< one line, with the unit
  double lo, hi;     ///< valid range, inclusive
};

/// The table as OptionInfo rows, default text from `defaults`.
template <class O>
std::vector<OptionInfo> ListNumbers(const std::vector<NumberField<O>>& fields, const O& defaults) {
  std::vector<OptionInfo> out;
  for (const auto& f : fields) out.push_back({f.key, FormatOptionNumber(defaults.*f.member), f.help, f.lo, f.hi});
  return out;
}

/// Overrides the members whose keys `r` was given.
template <class O>
void ReadNumbers(const OptionReader& r, const std::vector<NumberField<O>>& fields, O* o) {
  for (const auto& f : fields) r.Number(f.key, &(o->*f.member));
}

/// Every member within its range (options built in code, not parsed).
template <class O>
void CheckNumbers(const std::vector<NumberField<O>>& fields, const O& o) {
  for (const auto& f : fields)
    CheckOptionRange({f.key, "", f.help, f.lo, f.hi}, o.*f.member, FormatOptionNumber(o.*f.member));
}

}  // namespace sb::ctrl
