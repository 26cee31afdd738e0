#include "telemanip/sim/operator_profile.hpp"
#include "telemanip/common/units.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "telemanip/common/config_error.hpp"

namespace telemanip::sim {
namespace {

// Keyframes (t_s, gamma_deg) joined by straight lines.
std::vector<std::pair<double, double>> deg_keyframes(std::initializer_list<std::pair<double, double>> k) {
  std::vector<std::pair<double, double>> out;
  for (const auto& [t, g] : k) out.emplace_back(t, g * kDegToRad);
  return out;
}

// Like Fig. 6 of the paper: back and forth inside the reachable range, with three pushes
// well beyond it (+25, -25, +25 deg), each held for 6 s, then back to a valid angle.
std::vector<std::pair<double, double>> paper_profile() {
  return deg_keyframes({{0, 0},
                        {4, 0},
                        {8, 8},
                        {12, 8},
                        {14, 25},
                        {20, 25},
                        {23, 0},
                        {26, 0},
                        {29, -25},
                        {35, -25},
                        {38, -5},
                        {41, -5},
                        {44, 25},
                        {50, 25},
                        {53, 0},
                        {60, 0}});
}

// Pushes far beyond any object's reach and comes back, in both directions: holds inside the
// reachable range (+5, +5, -5, 0 deg, ending at 16, 39, 62, 70 s) between pushes to +70 and
// -70 deg, each held 6 s. What the Checker must survive without jamming.
std::vector<std::pair<double, double>> reach_profile() {
  return deg_keyframes({{0, 0},
                        {8, 0},
                        {10, 5},
                        {16, 5},
                        {22, 70},
                        {28, 70},
                        {31, 5},
                        {39, 5},
                        {45, -70},
                        {51, -70},
                        {54, -5},
                        {62, -5},
                        {64, 0},
                        {70, 0}});
}

std::vector<std::pair<double, double>> sine_profile() {
  // 8 deg amplitude, 12 s period, starting after 4 s at rest (grasp acquisition).
  std::vector<std::pair<double, double>> out{{0.0, 0.0}, {4.0, 0.0}};
  for (int i = 1; i <= 560; ++i) {
    const double t = 4.0 + i * 0.1;
    out.emplace_back(t, 8.0 * kDegToRad * std::sin(2.0 * kPi * (t - 4.0) / 12.0));
  }
  return out;
}

std::vector<std::pair<double, double>> steps_profile() {
  // Steps of 5 deg every 6 s (0.5 s ramps so the operator model can follow).
  std::vector<std::pair<double, double>> out{{0.0, 0.0}};
  const double levels[] = {0, 5, 10, 5, 0, -5, -10, -5, 0};
  double t = 4.0;
  for (double g : levels) {
    out.emplace_back(t, out.back().second);
    out.emplace_back(t + 0.5, g * kDegToRad);
    t += 6.0;
  }
  return out;
}

std::vector<std::pair<double, double>> load_csv(const std::string& path) {
  std::ifstream f(path);
  if (!f)
    throw ConfigError("operator profile '" + path + "': cannot read (not a built-in: paper, reach, sine, steps, hold)");
  std::vector<std::pair<double, double>> out;
  std::string line;
  int line_no = 0;
  while (std::getline(f, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (line_no == 1 && line.rfind("t_s", 0) == 0) continue;
    std::stringstream ss(line);
    std::string a, b, extra;
    double t = 0, g = 0;
    bool ok = static_cast<bool>(std::getline(ss, a, ',')) && static_cast<bool>(std::getline(ss, b, ','));
    ok = ok && !std::getline(ss, extra, ',');
    if (ok) {
      try {
        std::size_t na = 0, nb = 0;
        t = std::stod(a, &na);
        g = std::stod(b, &nb);
        ok = na == a.size() && (nb == b.size() || b.find_first_not_of(' ', nb) == std::string::npos);
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok || !std::isfinite(t) || !std::isfinite(g)) {
      throw ConfigError("operator profile '" + path + "' line " + std::to_string(line_no) +
                        ": expected 't_s,gamma_target_rad', got '" + line + "'");
    }
    if (!out.empty() && t <= out.back().first) {
      throw ConfigError("operator profile '" + path + "' line " + std::to_string(line_no) + ": t_s must increase");
    }
    out.emplace_back(t, g);
  }
  if (out.empty()) throw ConfigError("operator profile '" + path + "' has no rows");
  return out;
}

}  // namespace

OperatorProfile OperatorProfile::from_points(std::string name, std::vector<std::pair<double, double>> points) {
  OperatorProfile p;
  p.name_ = std::move(name);
  p.points_ = std::move(points);
  return p;
}

OperatorProfile OperatorProfile::from_name_or_file(const std::string& n) {
  if (n == "paper") return from_points(n, paper_profile());
  if (n == "sine") return from_points(n, sine_profile());
  if (n == "reach") return from_points(n, reach_profile());
  if (n == "steps") return from_points(n, steps_profile());
  if (n == "hold") return from_points(n, {{0.0, 0.0}});
  return from_points(n, load_csv(n));
}

double OperatorProfile::gamma_target_rad(double t_s) const {
  if (points_.empty()) return 0.0;
  if (t_s <= points_.front().first) return points_.front().second;
  if (t_s >= points_.back().first) return points_.back().second;
  const auto it = std::upper_bound(points_.begin(), points_.end(), t_s,
                                   [](double t, const std::pair<double, double>& p) { return t < p.first; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  return a.second + (b.second - a.second) * (t_s - a.first) / (b.first - a.first);
}

}  // namespace telemanip::sim
