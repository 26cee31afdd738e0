#pragma once
// Objects for the simulated hand, from TOML files:
//   shape = "box" | "cylinder" | "sphere" | "ellipsoid" | "prism"
//   size_mm: box full extents [x, y, z]; cylinder [radius, length]; sphere [radius];
//            ellipsoid semi-axes [a, b, c]; prism [length] with vertices_mm = [[x, y], ...]
//   mass_kg, friction (the true mu, unknown to the Checker)
// The object starts centred between the fingertips, x along the grasp line, z normal to the
// pinch plane (the rotation axis; cylinder and prism lengths lie along z).
#include <string>
#include <utility>
#include <vector>

namespace telemanip::sim {

struct ObjectSpec {
  std::string name;
  std::string shape;
  std::vector<double> size_mm;
  std::vector<std::pair<double, double>> vertices_mm;  // prism only, convex, counter-clockwise
  double mass_kg = 0.05;
  double friction = 0.8;
  // Half-width along the grasp line [m] (for placing the object; the Checker never sees it).
  double half_width_x_m() const;
};

// NAME of a shipped object (objects/NAME.toml) or a path to a .toml file. Throws ConfigError
// naming the file and the key for a bad file.
ObjectSpec load_object(const std::string& name_or_path);
ObjectSpec parse_object_toml(const std::string& text, const std::string& source_name);
// Names of the shipped objects.
std::vector<std::string> shipped_object_names();
std::string shipped_objects_dir();

}  // namespace telemanip::sim
