#include "heave/learning/random.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace heave::learning {

double Rng::normal() noexcept {
  // Marsaglia's polar method; u, v uniform on (−1, 1), accepted inside the unit disc (≈ 78.5 %).
  for (;;) {
    const double u = 2.0 * uniform01() - 1.0;
    const double v = 2.0 * uniform01() - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
  }
}

void Rng::fill_normal(Eigen::Ref<Eigen::VectorXd> out) noexcept {
  for (Eigen::Index i = 0; i < out.size(); ++i) out[i] = normal();
}

std::string Rng::save() const {
  std::ostringstream os;
  os << engine_;
  return os.str();
}

Rng Rng::restore(const std::string& text) {
  Rng rng;
  std::istringstream is(text);
  is >> rng.engine_;
  if (is.fail()) throw std::invalid_argument("Rng::restore: text is not a std::mt19937_64 state (312 integers)");
  return rng;
}

std::string hex_double(double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", value);
  return buf;
}

double parse_hex_double(const std::string& token, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(token.c_str(), &end);
  if (token.empty() || end != token.c_str() + token.size()) {
    throw std::invalid_argument(what + ": '" + token + "' is not a number (expected a hex float such as 0x1.8p+1)");
  }
  return v;
}

}  // namespace heave::learning
