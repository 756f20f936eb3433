// SessionRig: a SimRig as a learning session's rig (session::RigPort), for `heave demo`, the
// learning benchmark and the in-process learning tests. The session talks to it exactly as it talks
// to heave-rig over LCM; time is the simulated clock, so runs are reproducible bit for bit. Like
// heave-rig --raw it hands every tick's raw_sample_t to Session::on_raw in batches of
// raw_batch_t::MAX_SAMPLES, so the run directory keeps the samples its [log] filter chooses.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "heave/raw_batch_t.hpp"
#include "heave/session/session.hpp"
#include "heave/sim/plant.hpp"

namespace heave::simrig {

class SimRig;

struct SessionRigOptions {
  sim::Wing wing = sim::Wing::Rigid;
  // The plant's physical parameters (a plant file, heave/sim/plant_file.hpp); none =
  // PlantConfig::for_wing(wing). When set, `wing` is ignored; seed and noise_level apply either way.
  std::optional<sim::PlantConfig> plant;
  std::uint64_t seed = 1;
  double noise_level = 1.0;     // plant noise (turbulence, sensors); 0 = noise-free
  int status_every_ticks = 50;  // HEAVE_STATUS at 20 Hz, as heave-rig publishes it
  bool raw = true;              // HEAVE_RAW to Session::on_raw, as heave-rig --raw
  // Simulated time the rig keeps running (and its raw samples keep reaching the session) after the
  // session finished: the rig's stop, and for `heave excite` the spin-down with the plate at rest.
  double after_finish_s = 0.1;
};

class SessionRig final : public session::RigPort {
 public:
  explicit SessionRig(const SessionRigOptions& options);
  ~SessionRig() override;

  void send_policy(const heave::policy_t& msg) override;
  void send_command(const heave::command_t& msg) override;

  // Runs the rig under `session` until the session finishes or `max_sim_s` of simulated time pass.
  // Returns false on the time limit.
  bool run(session::Session& session, double max_sim_s);

  double sim_time_s() const;
  std::int64_t rejected_policies() const { return rejected_; }
  const std::string& last_rejection() const { return last_rejection_; }

 private:
  SessionRigOptions options_;
  std::unique_ptr<SimRig> rig_;
  void drain_raw(session::Session& session);

  heave::raw_batch_t batch_;  // capacity MAX_SAMPLES, reused
  std::int64_t rejected_ = 0;
  std::string last_rejection_;
};

}  // namespace heave::simrig
