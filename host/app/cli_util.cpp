#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "commands.hpp"

namespace heave::cli {

std::vector<double> parse_list(const std::string& text, const std::string& flag) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
      throw UsageError(flag + ": '" + item +
                       "' is not a finite number (expected a comma-separated list such as 0.5,0.9,1,0.9,0.5)");
    }
    out.push_back(v);
  }
  if (out.empty()) throw UsageError(flag + ": empty list (expected comma-separated numbers)");
  return out;
}

}  // namespace heave::cli
