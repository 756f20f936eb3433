// One reader for every TOML config of the project (heave-rig's rig.toml, heave learn's learn.toml):
// it reads one [section] key by key, checks each value's type (and range, where one is given),
// remembers every key it was asked for and rejects the ones nobody asked for. Every message names
// the source, the key and what would be right, and is thrown as heave::ConfigError.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "heave/common/error.hpp"

namespace heave::config {

// A number as every config message prints it (10 significant digits).
std::string format_number(double v);

// Parses TOML text; a syntax error becomes "<source>:<line>:<column>: TOML syntax error: <what>".
toml::table parse_toml(std::string_view text, std::string_view source);
// The whole file as text; ConfigError "<hint>" naming the path when it cannot be read.
std::string read_config_file(const std::string& path, std::string_view example_path);

class TomlSection {
 public:
  // [name] of root (absent: every read keeps its default). An empty name reads root itself.
  TomlSection(const toml::table& root, std::string name, std::string_view source);

  bool present() const noexcept { return table_ != nullptr; }
  const toml::table* table() const noexcept { return table_; }
  const std::string& name() const noexcept { return name_; }

  // Each read leaves dst alone when the key is absent (the documented default).
  TomlSection& real(std::string_view key, double& dst);
  // lo and hi inclusive, unless open_lo; the range goes into the message.
  TomlSection& real(std::string_view key, double& dst, double lo, double hi, bool open_lo = false);
  TomlSection& integer(std::string_view key, std::int64_t& dst);
  TomlSection& integer(std::string_view key, std::int32_t& dst);
  TomlSection& integer(std::string_view key, std::int32_t& dst, std::int64_t lo, std::int64_t hi);
  TomlSection& integer(std::string_view key, std::uint64_t& dst);
  TomlSection& boolean(std::string_view key, bool& dst);
  TomlSection& string(std::string_view key, std::string& dst);
  // A file path: a string without NUL characters; "" means none.
  TomlSection& path(std::string_view key, std::string& dst);
  // A key the caller reads itself (so it is not reported as unknown).
  TomlSection& also(std::string_view key);
  // Throws for the first key of the section nobody asked for, listing the known ones.
  void reject_unknown() const;

  // "<source>: <section>.<key>" (or "<source>: <key>" at the root).
  std::string where(std::string_view key) const;
  [[noreturn]] void fail(std::string_view key, const std::string& what) const;

 private:
  const toml::node* lookup(std::string_view key);

  std::string name_;
  std::string source_;
  const toml::table* table_ = nullptr;
  std::vector<std::string> known_;
};

}  // namespace heave::config
