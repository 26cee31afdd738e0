#pragma once
// A program's command line: its option table, any options outside the table, the --config
// file, --help and --options-json, parsed with the conventions of cli.hpp. The programs' mains
// use this rather than CLI::App, so that CLI11 (header-only, ~5 s of compile time per TU at
// -O2) is compiled once, in command_line.cpp, and not again in each of the seven mains.
//
//   CommandLine cli{"telemanip_sim: ...", "telemanip_sim"};
//   OptionTable table;
//   add_options(table, o);
//   cli.add(table);
//   if (int rc = cli.parse(argc, argv); rc >= 0) return rc;
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}  // namespace CLI

namespace telemanip {

class OptionTable;

class CommandLine {
 public:
  // with_config_file: --config FILE.toml sets any option (cli.hpp's enable_config_file).
  CommandLine(std::string description, std::string program_name, bool with_config_file = true);
  ~CommandLine();
  CommandLine(const CommandLine&) = delete;
  CommandLine& operator=(const CommandLine&) = delete;

  // The table's entries (once; it must outlive parse()).
  CommandLine& add(OptionTable& table);
  // Options outside a table (not in --options-json, not range-checked). show_default prints
  // the member's initial value in --help.
  CommandLine& text(std::string name, std::string& member, std::string help, bool show_default = false);
  CommandLine& number(std::string name, double& member, std::string help);  // default shown
  CommandLine& repeated(std::string name, std::vector<std::string>& member, std::string help);
  CommandLine& positional(std::string name, std::string& member, std::string help);

  // Returns -1 to go on, else the exit code: 0 after --help or --options-json, 2 after a parse
  // error (one line on stderr). With a table, its values are then range-checked and written
  // (OptionTable::finish: a range error throws ConfigError, which run_guarded makes exit 2).
  int parse(int argc, char** argv);

 private:
  std::unique_ptr<CLI::App> app_;
  OptionTable* table_ = nullptr;
};

}  // namespace telemanip
