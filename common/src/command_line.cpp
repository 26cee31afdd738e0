#include "telemanip/common/command_line.hpp"

#include <cstdio>
#include <utility>

#include "telemanip/common/cli.hpp"
#include "telemanip/common/option_table.hpp"

namespace telemanip {

CommandLine::CommandLine(std::string description, std::string program_name, bool with_config_file)
    : app_(std::make_unique<CLI::App>(std::move(description), std::move(program_name))) {
  if (with_config_file) enable_config_file(*app_);
}

CommandLine::~CommandLine() = default;

CommandLine& CommandLine::add(OptionTable& table) {
  table.add_to(*app_);
  table_ = &table;
  return *this;
}

CommandLine& CommandLine::text(std::string name, std::string& member, std::string help, bool show_default) {
  auto* option = app_->add_option(std::move(name), member, std::move(help));
  if (show_default) option->capture_default_str();
  return *this;
}

CommandLine& CommandLine::number(std::string name, double& member, std::string help) {
  app_->add_option(std::move(name), member, std::move(help))->capture_default_str();
  return *this;
}

CommandLine& CommandLine::repeated(std::string name, std::vector<std::string>& member, std::string help) {
  app_->add_option(std::move(name), member, std::move(help));
  return *this;
}

CommandLine& CommandLine::positional(std::string name, std::string& member, std::string help) {
  app_->add_option(std::move(name), member, std::move(help));
  return *this;
}

int CommandLine::parse(int argc, char** argv) {
  if (int rc = parse_command_line(*app_, argc, argv); rc >= 0) return rc;
  if (table_ == nullptr) return -1;
  if (table_->options_json_asked()) {
    std::fputs(table_->json().c_str(), stdout);
    return 0;
  }
  table_->finish();
  return -1;
}

}  // namespace telemanip
