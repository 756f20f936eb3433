// The page's files, built into the binary from host/monitor/www/ by cmake/embed_www.cmake, so the
// page always matches the server that sends it and nothing needs installing or finding at run time.
#pragma once

#include <cstddef>
#include <string_view>

namespace heave::monitor::detail {

struct Asset {
  const char* path;  // "/index.html"
  const char* mime;
  std::string_view body;
};

extern const Asset kAssets[];
extern const std::size_t kNumAssets;

}  // namespace heave::monitor::detail
