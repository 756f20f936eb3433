// The learning session as a pure state machine (docs/design.md §6.2): no sockets, no clock of its own.
// A driver feeds it the rig's HEAVE_STATUS and HEAVE_TRIAL messages and the time, and it answers
// through RigPort (policies and commands to send). `heave learn` drives it over LCM, `heave demo`
// and the tests drive it against a simulated rig in one process.
//
// What it does:
//  - brings the rig up: clears a fault left by an earlier host (once), CENTER, waits READY, loads
//    the first policy, START, then streams policies one period ahead (the rig double-buffers);
//  - primes (config.priming, priming.hpp): the first policies are the learner's mean (the START
//    policy on a new run), one seq per flap, until the plate's forward speed is steady; those
//    flaps are logged as "priming", are not trials and are not in the flap budget;
//  - attributes every flap to the policy seq the rig says it ran (trial_t.policy_seq), never to
//    "the last one sent": a late policy (POLICY_LATE, the rig repeated the old one) is a repeat
//    flap, logged and not used; the first flap after a change (TRANSIENT) is used, down-weighted or
//    skipped per config; a candidate runs settle_flaps + flaps_per_trial flaps (thesis §4.3.2.1);
//  - logs every flap (fsync) before using it, notes gaps in the rig's trial index and policies that
//    never ran, checkpoints session + learner after every flap, resumes from log + checkpoint;
//  - pauses on a rig fault, reports it, clears it (up to link.max_fault_clears) and carries on;
//  - stops on the flap budget, the convergence test or request_stop(): STOP, wait, flush.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "heave/command_t.hpp"
#include "heave/learning/weight_perturbation.hpp"
#include "heave/policy_t.hpp"
#include "heave/raw_batch_t.hpp"
#include "heave/session/config.hpp"
#include "heave/session/raw_log.hpp"
#include "heave/session/run_directory.hpp"
#include "heave/status_t.hpp"
#include "heave/trial_t.hpp"

namespace heave::session {

// Policies the rig may refuse in a row, with no new candidate run between, before the run fails with
// the rig's reason: the learner's mean stays inside the limits (docs/design.md §6.1), so a rig that
// keeps refusing checks limits other than the host's, and the run would otherwise repeat one policy
// for ever (§6.2).
inline constexpr int kMaxRigRefusalsInARow = 20;
// Draws the host refuses between two notes of it in session.log (the first is noted too).
inline constexpr std::int64_t kNoteEveryHostRefusals = 1000;

// The session's way out to the rig (LCM publish, or a simulated rig's submit_*).
class RigPort {
 public:
  virtual ~RigPort() = default;
  virtual void send_policy(const heave::policy_t& msg) = 0;
  virtual void send_command(const heave::command_t& msg) = 0;
};

// How one flap was used.
enum class FlapUse { Counted, Settle, TransientSkipped, Repeat, Foreign, Paused, Priming };
const char* flap_use_name(FlapUse u);

// One line of progress, after every flap.
struct Progress {
  std::int64_t flaps = 0;          // flaps received after priming (the budget counts these)
  std::int64_t priming_flaps = 0;  // flaps of the START policy while the plate spun up (all bring-ups)
  double last_speed_mps = 0.0;     // mean forward speed of the last priming flap (distance / period)
  std::int64_t trials = 0;         // trials told to the learner
  double last_reward = 0.0;        // of the last flap
  double moving_average = 0.0;     // of the last trials' rewards (window 50)
  double best_reward = 0.0;        // best trial reward so far
  std::int64_t max_flaps = 0;
  FlapUse last_use = FlapUse::Counted;
};

class SessionObserver {
 public:
  virtual ~SessionObserver() = default;
  virtual void on_progress(const Progress& /*p*/) {}
  virtual void on_note(const std::string& /*text*/) {}  // faults, gaps, state changes
  // After each trial told to the learner: its number (1-based, over the whole run) and reward.
  virtual void on_trial(std::int64_t /*trial*/, double /*reward*/) {}
};

class Session {
 public:
  enum class Phase { WaitRig, Clearing, Centering, Priming, Running, Paused, Stopping, Done, Failed };

  // A new run. `dir` may be null (tests that need no files); `observer` may be null.
  Session(const LearnConfig& config, RunDirectory* dir, RigPort& rig, SessionObserver* observer = nullptr);
  // Continues the run in `dir` (which must have a checkpoint): restores the learner and the
  // session, replays logged flaps the checkpoint had not absorbed, abandons candidates in flight.
  static std::unique_ptr<Session> resume(RunDirectory& dir, RigPort& rig, SessionObserver* observer = nullptr);
  ~Session();

  void start(double now_s);  // begin bringing the rig up
  void on_status(const heave::status_t& msg, double now_s);
  void on_trial(const heave::trial_t& msg, double now_s);
  // One HEAVE_RAW batch: each sample goes through the filter (config.log, raw_log.hpp), and each run
  // of consecutive kept samples is logged as one raw_batch_t event.
  void on_raw(const heave::raw_batch_t& msg);
  // Raw samples that never arrived: the gaps in HEAVE_RAW's tick counter (a UDP receive buffer
  // that overflowed, a lost datagram). The first gap is noted in session.log.
  std::int64_t raw_samples_lost() const { return raw_lost_; }
  void poll(double now_s);                    // heartbeats and timeouts; call at least every heartbeat_s
  void request_stop(const std::string& why);  // Ctrl-C: finish cleanly

  Phase phase() const { return phase_; }
  bool finished() const { return phase_ == Phase::Done || phase_ == Phase::Failed; }
  const std::string& outcome() const { return outcome_; }  // why it ended
  const Progress& progress() const { return progress_; }
  const heave::learning::WeightPerturbation& learner() const { return *learner_; }
  std::int64_t run_id() const { return run_id_; }
  Waveform mean_waveform() const;  // the learner's mean as a waveform at the run's T and A
  // The last trials' rewards, oldest first: at most recent_capacity() of them. The whole history
  // is in trials.csv; the session keeps only what the moving average and the convergence test read,
  // so its state (and the checkpoint) has one size however long the run (docs/design.md §6.3).
  const std::deque<double>& recent_rewards() const { return recent_rewards_; }
  std::size_t recent_capacity() const;
  std::int64_t gaps() const { return gaps_; }        // rig trial indices that never arrived
  std::int64_t skipped() const { return skipped_; }  // candidates sent that never ran (or whose flaps were lost)
  std::int64_t host_rejected() const { return host_rejected_; }  // draws beyond the limits, drawn again

  // The learner's configuration for this session config (thesis default with the config's values).
  static heave::learning::WeightPerturbationConfig learner_config(const LearnConfig& config);
  // The learning rate a solved model prior allows (docs/design.md §6.5, "Step"): the model predicts
  // the mean's stationary loss at kPriorStationaryLoss of its optimum's reward; +inf without one.
  static double prior_learning_rate_cap(const LearnConfig& config);
  static constexpr double kPriorStationaryLoss = 0.02;
  static const char* phase_name(Phase p);

 private:
  struct Candidate {
    heave::learning::Ask ask;
    int flaps = 0;    // flaps the rig ran with it
    int counted = 0;  // flaps counted into its trial
    double sum_w = 0.0, sum_wr = 0.0;
    bool sent = false, told = false;
    double sent_s = 0.0;  // when it was last sent (host clock; not checkpointed: resume re-sends)
  };

  void set_phase(Phase p, const std::string& why);
  void note(const std::string& text);
  void command(std::int8_t cmd, double now_s);
  void send_candidate(std::int64_t seq, double now_s);
  std::int64_t new_candidate();
  void maybe_send_next(double now_s);
  void process_flap(const heave::trial_t& msg, bool replay);
  FlapUse classify(const heave::trial_t& msg, Candidate* c, double& weight) const;
  // Priming (session_priming.cpp).
  void begin_priming();
  void prime_on_status(const heave::status_t& s, double now_s);
  void start_priming_run(double now_s);
  void send_priming_policy(double now_s);
  void priming_flap(const heave::trial_t& msg, bool replay);
  bool priming_rejected(const heave::status_t& s) const;
  bool is_priming_seq(std::int64_t seq) const;
  void finish_trial(std::int64_t seq, Candidate& c);
  void drop_skipped_before(std::int64_t seq);
  using CandidateIt = std::map<std::int64_t, Candidate>::iterator;
  CandidateIt forget(CandidateIt it);  // erase; an untold one is withdrawn from the learner
  void forget_all();
  void check_stop();
  void resend_lost_policy(const heave::status_t& s, double now_s);  // session_flow.cpp
  double moving_average() const;                                    // of the last kAverageWindow trials' rewards
  void begin_stop(const std::string& why, double now_s);
  void checkpoint();
  void keep_mean_within_limits();  // gives the learner the rig's limits as its feasible set
  std::string save_state() const;
  void restore_state(const std::string& text);
  void flap_row(const heave::trial_t& msg, FlapUse use, double weight);
  bool awaiting_sent_policy() const;  // a sent policy newer than the last flap has not run yet
  std::int64_t executing_seq() const;

  static constexpr std::size_t kAverageWindow = 50;  // trials in Progress::moving_average

  LearnConfig config_;
  RunDirectory* dir_;
  RigPort& rig_;
  SessionObserver* observer_;
  std::unique_ptr<heave::learning::WeightPerturbation> learner_;

  Phase phase_ = Phase::WaitRig;
  std::string outcome_;
  std::int64_t run_id_ = 0;
  std::int64_t next_seq_ = 1;  // seq of the next candidate
  std::int64_t command_seq_ = 1;
  std::map<std::int64_t, Candidate> candidates_;  // by policy seq, still in flight
  std::int64_t last_finished_seq_ = 0;
  std::int64_t last_rig_trial_ = -1;  // rig trial_index of the last flap (gap detection)
  std::int64_t rig_run_trials_ = 0;   // flaps since START (the rig restarts trial_index per START)
  std::int64_t trials_logged_ = 0;    // HEAVE_TRIAL records absorbed (resume replays the rest)
  std::int64_t gaps_ = 0;
  std::int64_t skipped_ = 0;
  std::int64_t host_rejected_ = 0;
  int rig_refusals_in_a_row_ = 0;  // rejections since a new candidate last ran (not saved)
  std::int64_t last_flap_seq_ = -1;
  bool late_hold_ = false;
  std::int8_t rig_state_ = -1;
  std::string last_fault_;  // the last FAULT/ESTOP status's "FAULT code N: message", for the notes
  int fault_clears_ = 0;
  bool stop_requested_ = false;
  bool start_sent_ = false;
  std::string stop_reason_;
  double phase_since_s_ = 0.0, last_status_s_ = 0.0, last_flap_s_ = 0.0, last_heartbeat_s_ = -1e9;
  double now_s_ = 0.0;
  Progress progress_;
  std::deque<double> recent_rewards_;
  RawLogFilter raw_filter_;
  heave::raw_batch_t raw_kept_;  // the kept run being gathered (its capacity is reused)
  std::int64_t raw_last_tick_ = -1, raw_lost_ = 0;
  std::optional<std::int64_t> log_mark_;  // events.lcmlog bytes at the restored checkpoint
  double best_reward_ = 0.0;
  double convergence_ref_ = 0.0;
  std::int64_t convergence_ref_trial_ = 0;
  // Priming of the current bring-up: its policies are seqs [first, last] (saved, so a resume still
  // knows their flaps); primed_ once it settled or gave up (or priming is off).
  SpeedSettling settling_;
  std::int64_t priming_first_seq_ = -1, priming_last_seq_ = -1;
  bool priming_running_ = false;
  bool primed_ = true;
};

}  // namespace heave::session
