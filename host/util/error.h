// host/util/error.h — what can go wrong, and the exit code each kind means.
// Owns: InputError (bad input: a file, an option, a job that cannot fit),
// the exit codes of docs/cli.md and the one rule mapping an error to its code.
// Every command, rank and test that turns an exception into an exit code
// asks exit_code_of(); nobody restates the rule.
#pragma once

#include <exception>
#include <stdexcept>

namespace pray {

// Bad input: a file that cannot be trusted, an option out of range, a job
// that cannot fit in memory.  what() is one line naming the file, the line
// or record (or the option) and the problem; the CLI prints it and exits 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Exit codes (docs/cli.md): 0 ok, 1 failure while running, 2 bad input or options.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

// kExitBadInput for an InputError, kExitFailure for anything else.
inline int exit_code_of(const std::exception& e) {
  return dynamic_cast<const InputError*>(&e) ? kExitBadInput : kExitFailure;
}

}  // namespace pray
