#pragma once
/// Results files: every file is written atomically (temp file in the same directory, then
/// rename), so a half-written summary never exists, and no results file ever holds NaN or
/// inf (JSON: null; CSV: an empty cell) — the status says why a number is missing.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace sb::bench {

/// Writes `content` to `path` atomically (path.tmp.<pid> + fsync + rename). Creates parent
/// directories. Throws std::runtime_error naming the path on I/O failure.
void WriteFileAtomic(const std::string& path, const std::string& content);

/// A JSON number, or null when not finite.
nlohmann::json Num(double v);
/// Replaces every non-finite number in `j` by null (recursively).
nlohmann::json Sanitized(const nlohmann::json& j);
/// Pretty JSON text of Sanitized(j).
std::string DumpJson(const nlohmann::json& j);
/// Parses a JSON file; throws std::runtime_error naming the path.
nlohmann::json ReadJsonFile(const std::string& path);

/// Column-oriented CSV built in memory and written atomically at the end (episodes are
/// short, and a partial steps.csv is still written on error: the runner calls Write in
/// every exit path).
/// Median of the finite values (mean of the two middle ones for an even count); NaN if none.
double FiniteMedian(std::vector<double> v);

class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> header) : header_(std::move(header)) {}
  /// Starts a row; cells are appended in header order.
  void NewRow() { rows_.emplace_back(); }
  void Add(double v);                 ///< shortest round-trip text; empty if not finite
  void Add(long long v);
  void Add(int v) { Add(static_cast<long long>(v)); }
  void Add(const std::string& s);     ///< quoted if it holds , " or newline
  /// The text of one cell, as Add writes it.
  static std::string Cell(double v);
  static std::string Cell(const std::string& s);
  std::string Text() const;           ///< throws std::logic_error on a ragged row (our bug)
  void Write(const std::string& path) const { WriteFileAtomic(path, Text()); }
  size_t NumRows() const { return rows_.size(); }
  const std::vector<std::string>& Header() const { return header_; }

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace sb::bench
