// The project's one exception base (docs/design.md §8.1). Outside the 1 kHz path, a failure throws
// a heave::Error (or a class derived from it) whose message names what was wrong and what would be
// right; the executables catch it at the top and map it to an exit code. Argument checks of the
// libraries' own APIs (a caller's bug) throw std::invalid_argument instead. The 1 kHz path throws
// nothing: it returns decisions. Checks of incoming messages return a Rejection (below).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

namespace heave {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A configuration file or text that cannot be used: TOML syntax, an unknown section or key, a value
// of the wrong type or out of its range, or values that contradict each other.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// Why a message or request was refused; empty (nullopt) when it was not. The LCM link's checks
// return one: a refusal is routine traffic reported to the host, not a failure, so it is a value.
using Rejection = std::optional<std::string>;

}  // namespace heave
