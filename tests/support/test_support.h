// tests/support/test_support.h — small helpers shared by the test folders.
#pragma once

#include <string>

namespace pray::test {

// A fresh directory under the build tree (or /tmp), removed at exit.
std::string temp_dir(const std::string& tag);

// Writes text to path (creating parents); returns path.
std::string write_file(const std::string& path, const std::string& text);

// Runs the pray binary (env PRAY_BINARY, set by CTest) with arguments.
struct RunResult {
  int exit_code = -1;
  std::string out, err;
};
// env: "NAME=value ..." prefixed to the command line.
RunResult run_pray(const std::string& args, const std::string& env = "");

std::string read_file(const std::string& path);

}  // namespace pray::test
