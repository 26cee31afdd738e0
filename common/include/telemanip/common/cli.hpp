#pragma once
// Command-line conventions shared by every program: options also from a TOML file given with
// --config (keys are the long option names), unknown keys an error, and any parse error one
// line on stderr with exit code 2.
#include <CLI/CLI.hpp>

namespace telemanip {

inline void enable_config_file(CLI::App& app) {
  app.set_config("--config", "", "TOML file with any of the options below (key = long option name)");
  app.allow_config_extras(CLI::config_extras_mode::error);
}

// Returns -1 to go on, else the exit code (0 after --help, 2 after an error).
inline int parse_command_line(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: error: %s\n", app.get_name().c_str(), e.what());
    return 2;
  }
  return -1;
}

}  // namespace telemanip
