#pragma once
// Schema-driven YAML reading/writing: each struct has one `Describe(Ar&, T&)` listing its
// keys, defaults (the struct's in-class values) and checks, and two archives walk it — the
// reader (validates, rejects unknown keys with a did-you-mean) and the writer (the resolved
// YAML). One description for both directions is what makes `resolved` round-trip exactly.
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

namespace sb::bench::yamlio {

/// A node as one line of YAML for error messages: a scalar as is, null as `null_text`, a
/// map/list in flow style ({a: 1}, [a, b]).
inline std::string FlowText(const YAML::Node& n, const char* null_text = "~") {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsNull()) return null_text;
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

/// A check returns "" when the value is fine, else what was expected ("must be > 0").
template <class T>
using Check = std::function<std::string(const T&)>;

inline Check<double> Positive() {
  return [](const double& v) { return v > 0 ? "" : "must be > 0"; };
}
inline Check<double> NonNegative() {
  return [](const double& v) { return v >= 0 ? "" : "must be >= 0"; };
}
inline Check<double> InRange(double lo, double hi) {
  return [lo, hi](const double& v) {
    return (v >= lo && v <= hi) ? std::string() : fmt::format("must be in [{}, {}]", lo, hi);
  };
}
inline Check<int> IntAtLeast(int lo) {
  return [lo](const int& v) { return v >= lo ? std::string() : fmt::format("must be >= {}", lo); };
}
inline Check<std::string> OneOf(std::vector<std::string> choices) {
  return [choices](const std::string& v) {
    for (const auto& c : choices)
      if (c == v) return std::string();
    std::string s = "must be one of";
    for (size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : " ") + choices[i];
    return s;
  };
}

int EditDistanceImpl(const std::string& a, const std::string& b);

/// UTF-8 text whose only control characters are newline and tab.
inline bool IsPlainText(const std::string& s) {
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) return false;
      ++i;
      continue;
    }
    const int len = (c & 0xe0) == 0xc0 ? 2 : (c & 0xf0) == 0xe0 ? 3 : (c & 0xf8) == 0xf0 ? 4 : 0;
    if (len == 0 || (len == 2 && c < 0xc2) || i + len > s.size()) return false;
    for (int k = 1; k < len; ++k)
      if ((static_cast<unsigned char>(s[i + k]) & 0xc0) != 0x80) return false;
    i += len;
  }
  return true;
}

/// Shortest text that parses back to the same double (fmt's "{}").
inline std::string FormatDouble(double v) { return fmt::format("{}", v); }

template <class T, class = void>
struct IsDescribed : std::false_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T>
struct IsVector<std::vector<T>> : std::true_type {};
template <class T>
struct IsArray : std::false_type {};
template <class T, size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};
template <class T>
struct IsStringMap : std::false_type {};
template <>
struct IsStringMap<std::map<std::string, std::string>> : std::true_type {};
template <class T>
struct IsOptional : std::false_type {};
template <class T>
struct IsOptional<std::optional<T>> : std::true_type {};

class Reader {
 public:
  Reader(const std::string& file, const YAML::Node& node, std::string path)
      : file_(file), node_(node), path_(std::move(path)) {}

  static constexpr bool kReading = true;

  template <class T>
  void Field(const char* key, T& value, Check<T> check = {}) {
    known_.emplace_back(key);
    const YAML::Node child = node_[key];
    if (!child.IsDefined()) return;  // absent: keep the in-class default
    Read(child, Join(key), value);
    if (check) {
      std::string expected = check(value);
      if (!expected.empty()) Fail(Join(key), Text(child), expected);
    }
  }
  /// Per-element check of an array / vector field.
  template <class T, class E>
  void Elements(const char* key, T& value, Check<E> check) {
    Field(key, value);
    for (size_t i = 0; i < value.size(); ++i) {
      std::string expected = check(value[i]);
      if (!expected.empty()) Fail(fmt::format("{}[{}]", Join(key), i), Stringify(value[i]), expected);
    }
  }

  /// After Describe: every key present must be a known one.
  void RejectUnknown() const {
    std::vector<std::string> seen;  // yaml-cpp keeps duplicate keys and lookups see the first only
    for (auto it = node_.begin(); it != node_.end(); ++it) {
      if (!it->first.IsScalar())  // YAML `? [a, b]: ...`: yaml-cpp would throw a bad conversion
        throw std::invalid_argument(fmt::format("{}:{}:{}: {}: a key must be a plain name", file_, it->first.Mark().line + 1,
                                                it->first.Mark().column + 1, path_.empty() ? "(top level)" : path_));
      const std::string k = it->first.as<std::string>();
      for (const auto& s : seen)
        if (s == k)
          throw std::invalid_argument(fmt::format("{}:{}:{}: duplicate key '{}'", file_, it->first.Mark().line + 1,
                                                  it->first.Mark().column + 1, Join(k)));
      seen.push_back(k);
      bool ok = false;
      for (const auto& kk : known_) ok = ok || kk == k;
      if (ok) continue;
      std::string best;
      int best_d = 1 << 30;
      for (const auto& kk : known_) {
        int d = EditDistanceImpl(k, kk);
        if (d < best_d) best_d = d, best = kk;
      }
      std::string msg = fmt::format("{}: unknown key '{}'", file_, Join(k));
      if (!best.empty() && best_d <= std::max<int>(2, static_cast<int>(k.size()) / 3))
        msg += fmt::format(" (did you mean '{}'?)", Join(best));
      else {
        msg += "; known keys here:";
        for (const auto& kk : known_) msg += " " + kk;
      }
      throw std::invalid_argument(msg);
    }
  }

  template <class T>
  static void ReadStruct(const std::string& file, const YAML::Node& n, const std::string& path, T& value);

  [[noreturn]] void Fail(const std::string& path, const std::string& value, const std::string& expected) const {
    throw std::invalid_argument(fmt::format("{}: {} = {}: {}", file_, path, value, expected));
  }

 private:
  std::string Join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  static std::string Text(const YAML::Node& n) { return FlowText(n, "null"); }
  template <class T>
  static std::string Stringify(const T& v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }

  template <class T>
  void Read(const YAML::Node& n, const std::string& path, T& value) const {
    if constexpr (std::is_same_v<T, bool>) {
      if (!n.IsScalar() || !YAML::convert<bool>::decode(n, value)) Fail(path, Text(n), "expected true or false");
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!n.IsScalar()) Fail(path, Text(n), "expected a string");
      value = n.Scalar();
      // Found by fuzzing: NUL, control bytes or broken UTF-8 do not survive the resolved YAML.
      if (!IsPlainText(value)) Fail(path, "<binary text>", "expected UTF-8 text without control characters");
    } else if constexpr (std::is_floating_point_v<T>) {
      if (!n.IsScalar() || !YAML::convert<T>::decode(n, value) || !std::isfinite(value))
        Fail(path, Text(n), "expected a finite number");
    } else if constexpr (std::is_integral_v<T>) {
      long long v = 0;
      if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) Fail(path, Text(n), "expected an integer");
      if (v < static_cast<long long>(std::numeric_limits<T>::min()) ||
          v > static_cast<long long>(std::numeric_limits<T>::max()))
        Fail(path, Text(n), "integer out of range");
      value = static_cast<T>(v);
    } else if constexpr (IsOptional<T>::value) {
      if (n.IsNull()) {
        value.reset();
      } else {
        typename T::value_type inner{};
        Read(n, path, inner);
        value = inner;
      }
    } else if constexpr (IsStringMap<T>::value) {
      // A flat mapping of plain names to scalars (controller options).
      value.clear();
      if (n.IsNull()) return;
      if (!n.IsMap()) Fail(path, Text(n), "expected a mapping of names to values");
      for (auto it = n.begin(); it != n.end(); ++it) {
        if (!it->first.IsScalar()) Fail(path, Text(n), "a key must be a plain name");
        const std::string k = it->first.Scalar();
        if (value.count(k))
          throw std::invalid_argument(fmt::format("{}:{}:{}: duplicate key '{}.{}'", file_, it->first.Mark().line + 1,
                                                  it->first.Mark().column + 1, path, k));
        std::string v;
        Read(it->second, path + "." + k, v);
        value[k] = v;
      }
    } else if constexpr (IsArray<T>::value) {
      if (!n.IsSequence() || n.size() != value.size())
        Fail(path, Text(n), fmt::format("expected a list of {} values", value.size()));
      for (size_t i = 0; i < value.size(); ++i) Read(n[i], fmt::format("{}[{}]", path, i), value[i]);
    } else if constexpr (IsVector<T>::value) {
      if (n.IsNull()) {
        value.clear();
        return;
      }
      if (!n.IsSequence()) Fail(path, Text(n), "expected a list");
      value.assign(n.size(), typename T::value_type{});
      for (size_t i = 0; i < n.size(); ++i) Read(n[i], fmt::format("{}[{}]", path, i), value[i]);
    } else {
      ReadStruct(file_, n, path, value);
    }
  }

  std::string file_;
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> known_;
};

class Writer {
 public:
  static constexpr bool kReading = false;
  explicit Writer(YAML::Node node) : node_(node) {}

  template <class T>
  void Field(const char* key, T& value, Check<T> = {}) {
    node_[key] = Encode(value);
  }
  template <class T, class E>
  void Elements(const char* key, T& value, Check<E>) {
    Field(key, value);
  }

  template <class T>
  static YAML::Node Encode(const T& value);

 private:
  YAML::Node node_;
};

template <class T>
YAML::Node Writer::Encode(const T& value) {
  if constexpr (std::is_same_v<T, bool>) {
    return YAML::Node(value);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return YAML::Node(value);
  } else if constexpr (std::is_floating_point_v<T>) {
    return YAML::Node(FormatDouble(value));
  } else if constexpr (std::is_integral_v<T>) {
    return YAML::Node(static_cast<long long>(value));
  } else if constexpr (IsStringMap<T>::value) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [k, v] : value) map[k] = v;
    return map;
  } else if constexpr (IsOptional<T>::value) {
    if (!value) return YAML::Node(YAML::NodeType::Null);
    return Encode(*value);
  } else if constexpr (IsArray<T>::value || IsVector<T>::value) {
    YAML::Node seq(YAML::NodeType::Sequence);
    bool scalars = true;
    for (const auto& v : value) {
      YAML::Node e = Encode(v);
      scalars = scalars && e.IsScalar();
      seq.push_back(e);
    }
    if (scalars) seq.SetStyle(YAML::EmitterStyle::Flow);
    return seq;
  } else {
    YAML::Node map(YAML::NodeType::Map);
    Writer w(map);
    Describe(w, const_cast<T&>(value));
    return map;
  }
}

template <class T>
void Reader::ReadStruct(const std::string& file, const YAML::Node& n, const std::string& path, T& value) {
  if (n.IsNull()) return;  // "key:" with nothing -> all defaults
  if (!n.IsMap()) {
    Reader r(file, n, path);
    r.Fail(path.empty() ? "<root>" : path, Text(n), "expected a mapping of keys");
  }
  Reader r(file, n, path);
  Describe(r, value);
  r.RejectUnknown();
}

}  // namespace sb::bench::yamlio
