#pragma once
#include <string>

namespace telemanip {

// Where a program's shipped data lives: the environment variable env_var when set, else
// <prefix>/share/telemanip/<subdir> beside an installed program (<prefix>/bin/<program>), wherever
// the prefix is, else build_tree_dir (the source folder, for a program run from its build tree).
std::string shipped_data_dir(const char* env_var, const char* subdir, const char* build_tree_dir);

}  // namespace telemanip
