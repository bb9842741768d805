#include "softbench/baselines/options.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

#include "softbench/common/check.h"

namespace sb::ctrl {

namespace {

std::string Field(const std::string& key) { return "controller.options." + key; }

std::string RangeText(const OptionInfo& info) {
  return "[" + FormatOptionNumber(info.lo) + ", " + FormatOptionNumber(info.hi) + "]";
}

// Parses the whole of `text` as a finite double.
bool ParseDouble(const std::string& text, double* v) {
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [end, ec] = std::from_chars(first, last, *v);
  return ec == std::errc() && end == last && std::isfinite(*v);
}

}  // namespace

void CheckOptionRange(const OptionInfo& info, double v, const std::string& text) {
  if (!std::isfinite(v) || v < info.lo || v > info.hi)
    InvalidArgument(Field(info.key), text, "must be a number in " + RangeText(info));
}

std::string FormatOptionNumber(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

OptionReader::OptionReader(const std::map<std::string, std::string>& kv, std::vector<OptionInfo> infos)
    : kv_(kv), infos_(std::move(infos)) {
  for (const auto& [key, value] : kv_) {
    bool known = false;
    for (const auto& i : infos_) known = known || i.key == key;
    if (known) continue;
    std::string names;
    for (const auto& i : infos_) names += (names.empty() ? "" : ", ") + i.key;
    InvalidArgument(Field(key), value, "unknown option, expected one of: " + names);
  }
}

const OptionInfo& OptionReader::Info(const std::string& key) const {
  const auto it = std::find_if(infos_.begin(), infos_.end(), [&](const OptionInfo& i) { return i.key == key; });
  SB_CHECK_MSG(it != infos_.end(), "option " << key << " is not in the controller's list");
  return *it;
}

void OptionReader::Number(const std::string& key, double* out) const {
  const OptionInfo& info = Info(key);
  const auto it = kv_.find(key);
  if (it == kv_.end()) return;
  double v = std::numeric_limits<double>::quiet_NaN();
  if (!ParseDouble(it->second, &v)) v = std::numeric_limits<double>::quiet_NaN();
  CheckOptionRange(info, v, it->second);
  *out = v;
}

void OptionReader::Integer(const std::string& key, int* out) const {
  double v = *out;
  Number(key, &v);
  if (v != std::floor(v)) InvalidArgument(Field(key), kv_.at(key), "must be a whole number in " + RangeText(Info(key)));
  *out = static_cast<int>(v);
}

void OptionReader::Choice(const std::string& key, const std::vector<std::string>& choices, std::string* out) const {
  Info(key);
  const auto it = kv_.find(key);
  if (it == kv_.end()) return;
  for (const auto& c : choices)
    if (c == it->second) {
      *out = c;
      return;
    }
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : " | ") + c;
  InvalidArgument(Field(key), it->second, "must be one of " + list);
}

}  // namespace sb::ctrl
