// Independent runs on a few threads: fn(0) .. fn(n - 1), at most `jobs` at once. The first
// exception thrown by any fn is rethrown after all threads end.
#pragma once

#include <cstddef>
#include <functional>

namespace heave::reproduce {

void parallel_for(std::size_t n, int jobs, const std::function<void(std::size_t)>& fn);

}  // namespace heave::reproduce
