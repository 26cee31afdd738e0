#pragma once
// What the simulated operator wants: a target object orientation gamma_target(t) [rad].
// Built-in profiles or a CSV file "t_s,gamma_target_rad" (linear interpolation, held after
// the last row).
#include <string>
#include <utility>
#include <vector>

namespace telemanip::sim {

class OperatorProfile {
 public:
  // NAME = paper | sine | steps | hold, or a path to a CSV file. Throws ConfigError naming the
  // file and line for a bad file.
  static OperatorProfile from_name_or_file(const std::string& name_or_path);
  static OperatorProfile from_points(std::string name, std::vector<std::pair<double, double>> points);

  double gamma_target_rad(double t_s) const;
  const std::string& name() const { return name_; }
  double duration_s() const { return points_.empty() ? 0.0 : points_.back().first; }

 private:
  std::string name_;
  std::vector<std::pair<double, double>> points_;  // (t_s, gamma_rad), t strictly increasing
};

}  // namespace telemanip::sim
