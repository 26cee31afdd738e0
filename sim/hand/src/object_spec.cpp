#include "telemanip/sim/object_spec.hpp"

#include "telemanip/common/data_dir.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "telemanip/common/config_error.hpp"

#ifndef TELEMANIP_OBJECTS_DIR
#define TELEMANIP_OBJECTS_DIR "remote_station/objects"
#endif

namespace telemanip::sim {

std::string shipped_objects_dir() {
  return shipped_data_dir("TELEMANIP_OBJECTS_DIR", "objects", TELEMANIP_OBJECTS_DIR);
}

std::vector<std::string> shipped_object_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(shipped_objects_dir(), ec)) {
    if (e.path().extension() == ".toml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

double ObjectSpec::half_width_x_m() const {
  if (shape == "box") return 0.5e-3 * size_mm[0];
  if (shape == "cylinder" || shape == "sphere") return 1e-3 * size_mm[0];
  if (shape == "ellipsoid") return 1e-3 * size_mm[0];
  double m = 0;
  for (const auto& v : vertices_mm) m = std::max(m, std::abs(v.first));
  return 1e-3 * m;
}

ObjectSpec parse_object_toml(const std::string& text, const std::string& src) {
  toml::table t;
  try {
    t = toml::parse(text, src);
  } catch (const toml::parse_error& e) {
    throw ConfigError("object '" + src + "': " + std::string(e.description()) + " (line " +
                      std::to_string(e.source().begin.line) + ")");
  }
  auto fail = [&](const std::string& key, const std::string& why) -> void {
    throw ConfigError("object '" + src + "': key '" + key + "' " + why);
  };
  static const char* known[] = {"name", "shape", "size_mm", "vertices_mm", "mass_kg", "friction", "description"};
  for (const auto& [k, v] : t) {
    if (std::find(std::begin(known), std::end(known), k.str()) == std::end(known))
      fail(std::string(k.str()), "is unknown");
  }
  ObjectSpec o;
  o.name = t["name"].value_or(std::filesystem::path(src).stem().string());
  const auto shape = t["shape"].value<std::string>();
  if (!shape) fail("shape", "is missing (box, cylinder, sphere, ellipsoid, prism)");
  o.shape = *shape;
  std::size_t want = 0;
  if (o.shape == "box" || o.shape == "ellipsoid")
    want = 3;
  else if (o.shape == "cylinder")
    want = 2;
  else if (o.shape == "sphere" || o.shape == "prism")
    want = 1;
  else
    fail("shape", "must be box, cylinder, sphere, ellipsoid or prism (got '" + o.shape + "')");
  const auto* size = t["size_mm"].as_array();
  if (!size) fail("size_mm", "is missing or not an array");
  for (const auto& e : *size) {
    const auto v = e.value<double>();
    if (!v || !(*v > 0.0) || !std::isfinite(*v)) fail("size_mm", "must hold positive numbers");
    o.size_mm.push_back(*v);
  }
  if (o.size_mm.size() != want) fail("size_mm", "needs " + std::to_string(want) + " values for a " + o.shape);
  if (o.shape == "prism") {
    const auto* verts = t["vertices_mm"].as_array();
    if (!verts || verts->size() < 3) fail("vertices_mm", "needs at least 3 [x, y] points for a prism");
    for (const auto& e : *verts) {
      const auto* xy = e.as_array();
      if (!xy || xy->size() != 2) fail("vertices_mm", "entries must be [x, y]");
      const auto x = (*xy)[0].value<double>(), y = (*xy)[1].value<double>();
      if (!x || !y) fail("vertices_mm", "entries must be numbers");
      o.vertices_mm.emplace_back(*x, *y);
    }
    // Convex and counter-clockwise: every turn is to the left.
    const auto& v = o.vertices_mm;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const auto& a = v[i];
      const auto& b = v[(i + 1) % v.size()];
      const auto& c = v[(i + 2) % v.size()];
      const double cross = (b.first - a.first) * (c.second - b.second) - (b.second - a.second) * (c.first - b.first);
      if (cross <= 0.0) fail("vertices_mm", "must be a convex polygon, counter-clockwise");
    }
  } else if (t.contains("vertices_mm")) {
    fail("vertices_mm", "is only for shape = \"prism\"");
  }
  const auto mass = t["mass_kg"].value<double>();
  if (!mass || !(*mass > 0.0) || *mass > 5.0) fail("mass_kg", "must be a number in (0, 5]");
  o.mass_kg = *mass;
  const auto mu = t["friction"].value<double>();
  if (!mu || !(*mu > 0.0) || *mu > 3.0) fail("friction", "must be a number in (0, 3]");
  o.friction = *mu;
  const double width_mm = 2e3 * o.half_width_x_m();
  if (width_mm < 15.0 || width_mm > 70.0) {
    throw ConfigError("object '" + src + "': width along the grasp line " + std::to_string(width_mm) +
                      " mm is outside what the pinch holds (15-70 mm)");
  }
  return o;
}

ObjectSpec load_object(const std::string& name_or_path) {
  std::string path = name_or_path;
  if (name_or_path.find('/') == std::string::npos && name_or_path.find(".toml") == std::string::npos) {
    path = shipped_objects_dir() + "/" + name_or_path + ".toml";
    if (!std::filesystem::exists(path)) {
      std::string list;
      for (const auto& n : shipped_object_names()) list += (list.empty() ? "" : ", ") + n;
      throw ConfigError("unknown object '" + name_or_path + "' (shipped: " + list + "; or give a FILE.toml)");
    }
  }
  std::ifstream f(path);
  if (!f) throw ConfigError("object file '" + path + "' cannot be read");
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_object_toml(ss.str(), path);
}

}  // namespace telemanip::sim
