#include "tsplib.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace adit::test {
namespace {

std::ifstream open(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  return in;
}

// "KEY : value" or "KEY: value" -> (KEY, value), both trimmed.
std::pair<std::string, std::string> split_header(const std::string& line) {
  const auto colon = line.find(':');
  const auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t\r");
    const auto e = s.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  if (colon == std::string::npos) return {trim(line), ""};
  return {trim(line.substr(0, colon)), trim(line.substr(colon + 1))};
}

}  // namespace

double TsplibInstance::distance(std::size_t i, std::size_t j) const {
  const double dx = x[i] - x[j];
  const double dy = y[i] - y[j];
  return std::floor(std::sqrt(dx * dx + dy * dy) + 0.5);
}

double TsplibInstance::closed_length(const std::vector<std::size_t>& order) const {
  double total = 0.0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    total += distance(order[k], order[(k + 1) % order.size()]);
  }
  return total;
}

TsplibInstance read_tsplib(const std::filesystem::path& file) {
  auto in = open(file);
  TsplibInstance inst;
  std::size_t dimension = 0;
  std::string line;
  while (std::getline(in, line)) {
    const auto [key, value] = split_header(line);
    if (key == "NAME") inst.name = value;
    if (key == "DIMENSION") dimension = std::stoul(value);
    if (key == "EDGE_WEIGHT_TYPE" && value != "EUC_2D") {
      throw std::runtime_error(file.string() + ": only EUC_2D is supported, got " + value);
    }
    if (key == "NODE_COORD_SECTION") break;
  }
  for (std::size_t k = 0; k < dimension; ++k) {
    std::size_t id = 0;
    double x = 0.0;
    double y = 0.0;
    if (!(in >> id >> x >> y) || id != k + 1) {
      throw std::runtime_error(file.string() + ": bad node line " + std::to_string(k + 1));
    }
    inst.x.push_back(x);
    inst.y.push_back(y);
  }
  if (dimension == 0) throw std::runtime_error(file.string() + ": no DIMENSION");
  return inst;
}

std::vector<std::size_t> read_tsplib_tour(const std::filesystem::path& file) {
  auto in = open(file);
  std::string line;
  while (std::getline(in, line) && split_header(line).first != "TOUR_SECTION") {
  }
  std::vector<std::size_t> order;
  long long node = 0;
  while (in >> node && node != -1) {
    if (node < 1) throw std::runtime_error(file.string() + ": bad node " + std::to_string(node));
    order.push_back(static_cast<std::size_t>(node - 1));
  }
  if (order.empty()) throw std::runtime_error(file.string() + ": empty TOUR_SECTION");
  return order;
}

std::optional<double> best_known_length(const std::filesystem::path& table,
                                        const std::string& name) {
  auto in = open(table);
  std::string line;
  while (std::getline(in, line)) {
    const auto [key, value] = split_header(line);
    if (key == name && !value.empty()) return std::stod(value);
  }
  return std::nullopt;
}

}  // namespace adit::test
