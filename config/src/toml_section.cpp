#include "heave/config/toml_section.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace heave::config {
namespace {

std::string range(double lo, double hi, bool open_lo) {
  return std::string(open_lo ? "(" : "[") + format_number(lo) + ", " + format_number(hi) + "]";
}

// Appended piece by piece: GCC 12 at -O3 warns (-Wrestrict, a false positive) on "[" + to_string().
std::string int_range(std::int64_t lo, std::int64_t hi) {
  std::string s = "[";
  s += std::to_string(lo);
  s += ", ";
  s += std::to_string(hi);
  s += "]";
  return s;
}

}  // namespace

std::string format_number(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

toml::table parse_toml(std::string_view text, std::string_view source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << source << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": TOML syntax error: " << e.description();
    throw ConfigError(os.str());
  }
}

std::string read_config_file(const std::string& path, std::string_view example_path) {
  std::ifstream in(path);
  if (!in)
    throw ConfigError("cannot open config file '" + path + "' (give an existing TOML file, e.g. " +
                      std::string(example_path) + ")");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TomlSection::TomlSection(const toml::table& root, std::string name, std::string_view source)
    : name_(std::move(name)), source_(source) {
  if (name_.empty()) {
    table_ = &root;
    return;
  }
  const toml::node* n = root.get(name_);
  if (n && !n->is_table()) throw ConfigError(source_ + ": " + name_ + " must be a table [" + name_ + "]");
  table_ = n ? n->as_table() : nullptr;
}

std::string TomlSection::where(std::string_view key) const {
  return source_ + ": " + (name_.empty() || key == name_ ? std::string(key) : name_ + "." + std::string(key));
}

void TomlSection::fail(std::string_view key, const std::string& what) const {
  throw ConfigError(where(key) + ": " + what);
}

const toml::node* TomlSection::lookup(std::string_view key) {
  if (std::find(known_.begin(), known_.end(), key) == known_.end()) known_.emplace_back(key);
  return table_ ? table_->get(key) : nullptr;
}

TomlSection& TomlSection::real(std::string_view key, double& dst) {
  if (const toml::node* n = lookup(key)) {
    if (!n->is_number()) throw ConfigError(where(key) + " must be a number");
    dst = n->value<double>().value_or(NAN);
  }
  return *this;
}

TomlSection& TomlSection::real(std::string_view key, double& dst, double lo, double hi, bool open_lo) {
  if (const toml::node* n = lookup(key)) {
    if (!n->is_number()) throw ConfigError(where(key) + " must be a number in " + range(lo, hi, open_lo));
    const double v = n->value<double>().value_or(NAN);
    if (!std::isfinite(v) || (open_lo ? v <= lo : v < lo) || v > hi)
      throw ConfigError(where(key) + " = " + format_number(v) + " is outside the allowed range " +
                        range(lo, hi, open_lo));
    dst = v;
  }
  return *this;
}

TomlSection& TomlSection::integer(std::string_view key, std::int64_t& dst) {
  if (const toml::node* n = lookup(key)) {
    if (!n->is_integer()) throw ConfigError(where(key) + " must be an integer");
    dst = n->value<std::int64_t>().value_or(dst);
  }
  return *this;
}

TomlSection& TomlSection::integer(std::string_view key, std::int32_t& dst) {
  std::int64_t v = dst;
  integer(key, v);
  dst = static_cast<std::int32_t>(v);
  return *this;
}

TomlSection& TomlSection::integer(std::string_view key, std::uint64_t& dst) {
  auto v = static_cast<std::int64_t>(dst);
  integer(key, v);
  dst = static_cast<std::uint64_t>(v);
  return *this;
}

TomlSection& TomlSection::integer(std::string_view key, std::int32_t& dst, std::int64_t lo, std::int64_t hi) {
  if (const toml::node* n = lookup(key)) {
    if (!n->is_integer()) throw ConfigError(where(key) + " must be an integer in " + int_range(lo, hi));
    const std::int64_t v = n->value<std::int64_t>().value_or(0);
    if (v < lo || v > hi)
      throw ConfigError(where(key) + " = " + std::to_string(v) + " is outside the allowed range " + int_range(lo, hi));
    dst = static_cast<std::int32_t>(v);
  }
  return *this;
}

TomlSection& TomlSection::boolean(std::string_view key, bool& dst) {
  if (const toml::node* n = lookup(key)) {
    if (!n->is_boolean()) throw ConfigError(where(key) + " must be true or false");
    dst = n->value<bool>().value_or(dst);
  }
  return *this;
}

TomlSection& TomlSection::string(std::string_view key, std::string& dst) {
  if (const toml::node* n = lookup(key)) {
    if (!n->is_string()) throw ConfigError(where(key) + " must be a string");
    dst = n->value<std::string>().value_or("");
  }
  return *this;
}

TomlSection& TomlSection::path(std::string_view key, std::string& dst) {
  if (const toml::node* n = lookup(key)) {
    if (!n->is_string()) throw ConfigError(where(key) + " must be a string (a file path, or \"\" for none)");
    dst = n->value<std::string>().value_or("");
    if (dst.find('\0') != std::string::npos) throw ConfigError(where(key) + " contains a NUL character");
  }
  return *this;
}

TomlSection& TomlSection::also(std::string_view key) {
  lookup(key);
  return *this;
}

void TomlSection::reject_unknown() const {
  if (!table_) return;
  for (auto&& [k, v] : *table_) {
    if (std::find(known_.begin(), known_.end(), k.str()) != known_.end()) continue;
    std::string list;
    for (const auto& s : known_) list += (list.empty() ? "" : ", ") + s;
    const std::string scope = name_.empty() ? std::string("the file") : "[" + name_ + "]";
    throw ConfigError(where(k.str()) + " is not a known key; known keys of " + scope + ": " + list);
  }
}

}  // namespace heave::config
