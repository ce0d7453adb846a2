#pragma once

// A small reader of TSPLIB95 files (EUC_2D instances, optimal tours, the table of best known
// tour lengths), for the tour tests and benchmarks.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace adit::test {

/// A TSPLIB EUC_2D instance.
struct TsplibInstance {
  std::string name;
  std::vector<double> x;  ///< node coordinates, in file order (TSPLIB node k is index k-1)
  std::vector<double> y;

  /// TSPLIB EUC_2D distance between nodes i and j: nint of the Euclidean distance.
  [[nodiscard]] double distance(std::size_t i, std::size_t j) const;
  /// Length of the closed tour `order` (0-based node indices) in the TSPLIB metric.
  [[nodiscard]] double closed_length(const std::vector<std::size_t>& order) const;
};

/// Reads a `.tsp` file; throws std::runtime_error when it is not a readable EUC_2D instance.
[[nodiscard]] TsplibInstance read_tsplib(const std::filesystem::path& file);

/// Reads a `.opt.tour` file as 0-based node indices; throws std::runtime_error when unreadable.
[[nodiscard]] std::vector<std::size_t> read_tsplib_tour(const std::filesystem::path& file);

/// The length listed for `name` in a "name : length" table (TSPLIB's bestSolutions.txt).
[[nodiscard]] std::optional<double> best_known_length(const std::filesystem::path& table,
                                                      const std::string& name);

}  // namespace adit::test
