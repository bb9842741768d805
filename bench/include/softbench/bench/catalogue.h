#pragma once
/// The shipped scenarios, suites, sweeps and Jacobian studies (assets/<kind>/*.yaml).
#include <string>
#include <vector>

namespace sb::bench {

struct CatalogueEntry {
  std::string name;         ///< file stem, e.g. "T1.1" or "ci"
  std::string path;         ///< absolute path
  std::string description;  ///< the file's `description` (first line)
};

std::vector<CatalogueEntry> ListScenarios();  ///< sorted by name
std::vector<CatalogueEntry> ListSuites();
std::vector<CatalogueEntry> ListSweeps();           ///< assets/sweeps
std::vector<CatalogueEntry> ListJacobianStudies();  ///< assets/jacobians

/// A scenario given as a path, or a shipped name ("T1.1"). Throws std::invalid_argument
/// with a did-you-mean when neither exists.
std::string ResolveScenarioPath(const std::string& name_or_path);
/// A suite given as a path or a shipped name ("ci").
std::string ResolveSuitePath(const std::string& name_or_path);

}  // namespace sb::bench
