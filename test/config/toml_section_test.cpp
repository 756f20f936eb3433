// The one TOML reader (heave/config/toml_section.hpp): each read checks its type (and range),
// absent keys keep their defaults, unknown keys are named with the known ones, and every message
// names the source and the key.
#include "heave/config/toml_section.hpp"

#include <cstdint>
#include <string>

#include <gtest/gtest.h>

namespace heave::config {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TomlSection, ReadsEachTypeAndKeepsDefaultsForAbsentKeys) {
  const toml::table root = parse_toml("[s]\nx = 1.5\nn = 7\nb = true\nname = \"abc\"\n", "t.toml");
  double x = 0, y = 9;
  std::int64_t n = 0;
  std::int32_t m = 3;
  bool b = false;
  std::string name, path = "keep";
  TomlSection(root, "s", "t.toml")
      .real("x", x)
      .real("y", y)
      .integer("n", n)
      .integer("m", m)
      .boolean("b", b)
      .string("name", name)
      .path("p", path)
      .reject_unknown();
  EXPECT_EQ(x, 1.5);
  EXPECT_EQ(y, 9.0);
  EXPECT_EQ(n, 7);
  EXPECT_EQ(m, 3);
  EXPECT_TRUE(b);
  EXPECT_EQ(name, "abc");
  EXPECT_EQ(path, "keep");
}

TEST(TomlSection, AnIntegerIsANumberButNotTheOtherWayRound) {
  const toml::table root = parse_toml("[s]\nx = 2\nn = 2.5\n", "t.toml");
  double x = 0;
  std::int64_t n = 0;
  TomlSection s(root, "s", "t.toml");
  s.real("x", x);
  EXPECT_EQ(x, 2.0);
  EXPECT_EQ(error_of([&] { s.integer("n", n); }), "t.toml: s.n must be an integer");
}

TEST(TomlSection, WrongTypesNameTheKeyAndWhatWouldBeRight) {
  const toml::table root = parse_toml("[s]\nx = \"a\"\nb = 1\nt = 3\n", "t.toml");
  double x = 0;
  bool b = false;
  std::string t;
  TomlSection s(root, "s", "t.toml");
  EXPECT_EQ(error_of([&] { s.real("x", x); }), "t.toml: s.x must be a number");
  EXPECT_EQ(error_of([&] { s.real("x", x, 0.0, 1.0); }), "t.toml: s.x must be a number in [0, 1]");
  EXPECT_EQ(error_of([&] { s.boolean("b", b); }), "t.toml: s.b must be true or false");
  EXPECT_EQ(error_of([&] { s.string("t", t); }), "t.toml: s.t must be a string");
}

TEST(TomlSection, RangesAreCheckedWithTheirOwnBrackets) {
  const toml::table root = parse_toml("[s]\nlo = 0.0\nhi = 2.0\nk = 0\nnan = nan\n", "t.toml");
  double v = 0.5;
  std::int32_t k = 1;
  TomlSection s(root, "s", "t.toml");
  EXPECT_EQ(error_of([&] { s.real("lo", v, 0.0, 1.0, true); }), "t.toml: s.lo = 0 is outside the allowed range (0, 1]");
  EXPECT_EQ(v, 0.5) << "a refused value is not stored";
  EXPECT_EQ(error_of([&] { s.real("lo", v, 0.0, 1.0); }), "");
  EXPECT_EQ(v, 0.0);
  EXPECT_EQ(error_of([&] { s.real("hi", v, 0.0, 1.0); }), "t.toml: s.hi = 2 is outside the allowed range [0, 1]");
  EXPECT_NE(error_of([&] { s.real("nan", v, -1.0, 1.0); }).find("outside the allowed range"), std::string::npos);
  EXPECT_EQ(error_of([&] { s.integer("k", k, 1, 10); }), "t.toml: s.k = 0 is outside the allowed range [1, 10]");
  EXPECT_EQ(k, 1);
}

TEST(TomlSection, UnknownKeysAreNamedWithTheKnownOnes) {
  const toml::table root = parse_toml("top = 1\n[s]\nalpha = 1.0\nbetta = 2.0\n", "t.toml");
  double a = 0, b = 0;
  TomlSection s(root, "s", "t.toml");
  s.real("alpha", a).real("beta", b).also("gamma");
  EXPECT_EQ(error_of([&] { s.reject_unknown(); }),
            "t.toml: s.betta is not a known key; known keys of [s]: alpha, beta, gamma");
  std::int64_t top = 0;
  TomlSection r(root, "", "t.toml");
  r.integer("top", top);
  EXPECT_EQ(error_of([&] { r.reject_unknown(); }), "t.toml: s is not a known key; known keys of the file: top");
  r.also("s");
  EXPECT_EQ(error_of([&] { r.reject_unknown(); }), "");
}

TEST(TomlSection, AnAbsentSectionReadsNothingAndAScalarIsNotASection) {
  const toml::table root = parse_toml("s = 3\n", "t.toml");
  double x = 4;
  TomlSection absent(root, "other", "t.toml");
  EXPECT_FALSE(absent.present());
  absent.real("x", x).reject_unknown();
  EXPECT_EQ(x, 4.0);
  EXPECT_EQ(error_of([&] { TomlSection(root, "s", "t.toml"); }), "t.toml: s must be a table [s]");
}

TEST(TomlSection, APathMayBeEmptyButHoldsNoNul) {
  const toml::table root = parse_toml("[s]\nok = \"\"\nbad = \"a\\u0000b\"\nnum = 1\n", "t.toml");
  std::string p = "x";
  TomlSection s(root, "s", "t.toml");
  s.path("ok", p);
  EXPECT_EQ(p, "");
  EXPECT_EQ(error_of([&] { s.path("bad", p); }), "t.toml: s.bad contains a NUL character");
  EXPECT_EQ(error_of([&] { s.path("num", p); }), "t.toml: s.num must be a string (a file path, or \"\" for none)");
}

TEST(TomlSection, SyntaxErrorsAndMissingFilesNameWhereAndWhat) {
  const std::string e = error_of([] { parse_toml("[s\n", "t.toml"); });
  EXPECT_EQ(e.rfind("t.toml:1:", 0), 0u) << e;
  EXPECT_NE(e.find("TOML syntax error"), std::string::npos) << e;
  const std::string m = error_of([] { read_config_file("/nonexistent/heave.toml", "firmware/config/rig.toml"); });
  EXPECT_NE(m.find("'/nonexistent/heave.toml'"), std::string::npos) << m;
  EXPECT_NE(m.find("firmware/config/rig.toml"), std::string::npos) << m;
}

}  // namespace
}  // namespace heave::config
