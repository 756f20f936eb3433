// Counting heap allocations, so a test can show a path allocation-free (docs/design.md §4.5: the
// 1 kHz tick never allocates). Linking the OBJECT library heave_allocation_counter replaces the
// global operator new and delete with ones that count while a CountingAllocations scope is open
// (or start_counting() has been called), so a test that links it is its own binary.
#pragma once

namespace heave::test {

void start_counting() noexcept;  // resets the count
void stop_counting() noexcept;
long allocations() noexcept;  // counted since the last start_counting()

// Counts from construction to destruction.
class CountingAllocations {
 public:
  CountingAllocations() noexcept { start_counting(); }
  ~CountingAllocations() { stop_counting(); }
  CountingAllocations(const CountingAllocations&) = delete;
  CountingAllocations& operator=(const CountingAllocations&) = delete;
};

}  // namespace heave::test
