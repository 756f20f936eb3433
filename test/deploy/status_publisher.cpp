// Fixture of the deploy tests: publishes HEAVE_STATUS as a rig in a given state would, so that
// heave-deploy's refusal to deploy onto a RUNNING rig is checked without a learning run.
//   deploy_status_publisher URL STATE VERSION SECONDS     (STATE: a status_t constant, e.g. 3)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include <lcm/lcm-cpp.hpp>

#include "heave/status_t.hpp"

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: deploy_status_publisher URL STATE VERSION SECONDS\n");
    return 2;
  }
  lcm::LCM lcm(argv[1]);
  if (!lcm.good()) {
    std::fprintf(stderr, "deploy_status_publisher: cannot open LCM at %s\n", argv[1]);
    return 1;
  }
  heave::status_t s{};
  s.state = static_cast<int8_t>(std::atoi(argv[2]));
  s.version = argv[3];
  s.pending_seq = s.rejected_seq = -1;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::atof(argv[4]));
  while (std::chrono::steady_clock::now() < end) {
    s.utime = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
                  .count();
    ++s.ticks;
    lcm.publish("HEAVE_STATUS", &s);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // 20 Hz, the rig's default
  }
  return 0;
}
