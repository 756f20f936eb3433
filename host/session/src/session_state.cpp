// Session persistence: the checkpoint (TOML, doubles as exact hex text) and resume from the run
// directory's checkpoint + event log, so no flap the rig reported is lost or counted twice.
#include <algorithm>
#include <deque>
#include <sstream>

#include <toml++/toml.h>

#include "heave/learning/random.hpp"
#include "heave/session/session.hpp"

namespace heave::session {
namespace {

using heave::learning::hex_double;
using heave::learning::parse_hex_double;

toml::array hex_array(const Eigen::VectorXd& v) {
  toml::array a;
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(hex_double(v[i]));
  return a;
}

Eigen::VectorXd parse_vector(const toml::node* n, const std::string& what) {
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a) throw RunDirError("checkpoint: " + what + " missing or not an array");
  Eigen::VectorXd v(static_cast<Eigen::Index>(a->size()));
  for (std::size_t i = 0; i < a->size(); ++i) {
    const auto s = (*a)[i].value<std::string>();
    if (!s) throw RunDirError("checkpoint: " + what + " element is not a hex-double string");
    v[static_cast<Eigen::Index>(i)] = parse_hex_double(*s, what);
  }
  return v;
}

std::int64_t get_int(const toml::table& t, const char* key) {
  const auto v = t[key].value<std::int64_t>();
  if (!v) throw RunDirError(std::string("checkpoint: session.") + key + " missing");
  return *v;
}

double get_hex(const toml::table& t, const char* key) {
  const auto v = t[key].value<std::string>();
  if (!v) throw RunDirError(std::string("checkpoint: ") + key + " missing");
  return parse_hex_double(*v, key);
}

// The rewards of the last trials and the number of trials, from a checkpoint's [session].
void restore_rewards(const toml::table& s, std::size_t capacity, std::deque<double>& recent, std::int64_t& trials) {
  recent.clear();
  if (s.get("recent_rewards")) {
    const Eigen::VectorXd r = parse_vector(s.get("recent_rewards"), "session.recent_rewards");
    recent.assign(r.data(), r.data() + r.size());
    trials = get_int(s, "trials");
  } else {  // a checkpoint written before state replaced history: every trial's reward
    const Eigen::VectorXd r = parse_vector(s.get("rewards"), "session.rewards");
    recent.assign(r.data(), r.data() + r.size());
    trials = static_cast<std::int64_t>(r.size());
  }
  if (static_cast<std::int64_t>(recent.size()) > trials)
    throw RunDirError("checkpoint: session.recent_rewards has " + std::to_string(recent.size()) +
                      " entries but session.trials is " + std::to_string(trials) +
                      " (expected no more rewards than trials)");
  while (recent.size() > capacity) recent.pop_front();
}

}  // namespace

std::size_t Session::recent_capacity() const {
  return std::max(kAverageWindow, 2 * static_cast<std::size_t>(std::max(config_.stop.convergence_window, 0)));
}

double Session::moving_average() const {
  const std::size_t n = std::min(kAverageWindow, recent_rewards_.size());
  double sum = 0.0;
  for (std::size_t i = recent_rewards_.size() - n; i < recent_rewards_.size(); ++i) sum += recent_rewards_[i];
  return n == 0 ? 0.0 : sum / static_cast<double>(n);
}

// State, not history: every entry below has a size fixed by the config, so the checkpoint written
// after each flap costs the same at flap 100,000 as at flap 1 (docs/design.md §6.3).
std::string Session::save_state() const {
  toml::array rewards;
  for (double r : recent_rewards_) rewards.push_back(hex_double(r));
  const CsvMarks marks = dir_ ? dir_->csv_marks() : CsvMarks{};
  toml::table session{
      {"run_id", run_id_},
      {"next_seq", next_seq_},
      {"last_finished_seq", last_finished_seq_},
      {"last_rig_trial", last_rig_trial_},
      {"trials_logged", trials_logged_},
      {"gaps", gaps_},
      {"flaps", progress_.flaps},
      {"priming_flaps", progress_.priming_flaps},
      {"priming_first_seq", priming_first_seq_},
      {"priming_last_seq", priming_last_seq_},
      {"fault_clears", fault_clears_},
      {"best_reward", hex_double(best_reward_)},
      {"csv_flaps_bytes", static_cast<std::int64_t>(marks.flaps_bytes)},
      {"csv_trials_bytes", static_cast<std::int64_t>(marks.trials_bytes)},
      {"log_bytes", static_cast<std::int64_t>(marks.log_bytes)},
      {"trials", progress_.trials},
      {"recent_rewards", rewards},
  };
  toml::array cands;
  for (const auto& [seq, c] : candidates_) {
    cands.push_back(toml::table{
        {"seq", seq},
        {"nominal", c.ask.kind == heave::learning::Ask::Kind::Nominal},
        {"mirrored", c.ask.kind == heave::learning::Ask::Kind::Mirrored},
        {"trial", static_cast<std::int64_t>(c.ask.trial)},
        {"z", hex_array(c.ask.z)},
        {"policy", hex_array(c.ask.policy)},
        {"flaps", c.flaps},
        {"counted", c.counted},
        {"sum_w", hex_double(c.sum_w)},
        {"sum_wr", hex_double(c.sum_wr)},
        {"sent", c.sent},
        {"told", c.told},
    });
  }
  toml::table root{{"session", session}, {"learner", toml::table{{"state", learner_->save()}}}, {"candidate", cands}};
  std::ostringstream os;
  os << "# heave learn checkpoint: session and learner state after the last flap.\n" << root << "\n";
  return os.str();
}

void Session::restore_state(const std::string& text) {
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view("checkpoint.toml"));
  } catch (const toml::parse_error& e) {
    throw RunDirError(std::string("checkpoint.toml is not valid TOML: ") + std::string(e.description()));
  }
  const toml::table* s = root["session"].as_table();
  const auto learner_text = root["learner"]["state"].value<std::string>();
  if (!s || !learner_text) throw RunDirError("checkpoint.toml: [session] or learner.state missing");
  run_id_ = get_int(*s, "run_id");
  next_seq_ = get_int(*s, "next_seq");
  last_finished_seq_ = get_int(*s, "last_finished_seq");
  last_rig_trial_ = get_int(*s, "last_rig_trial");
  trials_logged_ = get_int(*s, "trials_logged");
  gaps_ = get_int(*s, "gaps");
  progress_.flaps = get_int(*s, "flaps");
  // Absent from checkpoints written before priming existed: no flap of theirs was a priming flap.
  progress_.priming_flaps = (*s)["priming_flaps"].value_or(std::int64_t{0});
  priming_first_seq_ = (*s)["priming_first_seq"].value_or(std::int64_t{-1});
  priming_last_seq_ = (*s)["priming_last_seq"].value_or(std::int64_t{-1});
  fault_clears_ = static_cast<int>(get_int(*s, "fault_clears"));
  best_reward_ = get_hex(*s, "best_reward");
  restore_rewards(*s, recent_capacity(), recent_rewards_, progress_.trials);
  learner_ = std::make_unique<heave::learning::WeightPerturbation>(
      heave::learning::WeightPerturbation::restore(*learner_text));
  keep_mean_within_limits();  // the predicate is not part of the learner's saved state
  candidates_.clear();
  if (const toml::array* cands = root["candidate"].as_array()) {
    for (const auto& node : *cands) {
      const toml::table* t = node.as_table();
      if (!t) throw RunDirError("checkpoint.toml: a [[candidate]] is not a table");
      Candidate c;
      // "mirrored" is absent from checkpoints written before the antithetic baseline existed.
      const auto flag = [t](const char* key) { return t->get(key) && (*t)[key].value<bool>().value_or(false); };
      c.ask.kind = flag("nominal")    ? heave::learning::Ask::Kind::Nominal
                   : flag("mirrored") ? heave::learning::Ask::Kind::Mirrored
                                      : heave::learning::Ask::Kind::Perturbed;
      c.ask.trial = static_cast<std::uint64_t>(get_int(*t, "trial"));
      c.ask.z = parse_vector(t->get("z"), "candidate.z");
      c.ask.policy = parse_vector(t->get("policy"), "candidate.policy");
      c.flaps = static_cast<int>(get_int(*t, "flaps"));
      c.counted = static_cast<int>(get_int(*t, "counted"));
      c.sum_w = get_hex(*t, "sum_w");
      c.sum_wr = get_hex(*t, "sum_wr");
      c.sent = (*t)["sent"].value_or(false);
      c.told = (*t)["told"].value_or(false);
      candidates_.emplace(get_int(*t, "seq"), std::move(c));
    }
  }
  progress_.best_reward = best_reward_;
  progress_.moving_average = moving_average();
  log_mark_ = (*s)["log_bytes"].value<std::int64_t>();
  if (dir_) {
    const CsvMarks marks{static_cast<std::uint64_t>(get_int(*s, "csv_flaps_bytes")),
                         static_cast<std::uint64_t>(get_int(*s, "csv_trials_bytes")), 0};
    dir_->truncate_csv(marks);
  }
}

void Session::checkpoint() {
  if (dir_) dir_->write_checkpoint(save_state());
}

std::unique_ptr<Session> Session::resume(RunDirectory& dir, RigPort& rig, SessionObserver* observer) {
  const auto text = dir.read_checkpoint();
  if (!text)
    throw RunDirError(dir.path().string() +
                      ": no checkpoint.toml, so the run never sent a policy; "
                      "start a new run instead of --resume");
  auto s = std::make_unique<Session>(dir.config(), &dir, rig, observer);
  s->restore_state(*text);
  s->progress_.max_flaps = dir.config().stop.max_flaps;
  LogChannels ch{dir.config().link.policy_channel, dir.config().link.command_channel, dir.config().link.trial_channel,
                 dir.config().link.status_channel, dir.config().link.raw_channel};
  // Only what was logged after the checkpoint is read (its byte mark), so a resume costs the same
  // after a day as after a minute; a checkpoint without the mark reads the log from the start.
  const std::uint64_t from = s->log_mark_ ? static_cast<std::uint64_t>(*s->log_mark_) : 0;
  const auto events = RunDirectory::read_log(dir.path() / RunDirectory::kLogFile, ch, from);
  std::int64_t trials_in_log = s->log_mark_ ? s->trials_logged_ : 0, max_seq = 0;
  for (const auto& e : events) {
    if (e.kind == LoggedEvent::Kind::Policy && e.policy.run_id == s->run_id_) max_seq = std::max(max_seq, e.policy.seq);
    if (e.kind != LoggedEvent::Kind::Trial) continue;
    // Flaps logged after the checkpoint was written: absorb them now, exactly once.
    if (++trials_in_log > s->trials_logged_) s->process_flap(e.trial, true);
  }
  s->next_seq_ = std::max(s->next_seq_, max_seq + 1);
  if (!s->candidates_.empty()) {
    s->note("resume: abandoning " + std::to_string(s->candidates_.size()) +
            " candidate(s) in flight when the session stopped (the rig restarts from a new policy)");
    s->forget_all();
  }
  s->note("resume: " + std::to_string(s->progress_.flaps) + " flaps and " + std::to_string(s->progress_.trials) +
          " trials so far (and " + std::to_string(s->progress_.priming_flaps) +
          " priming flaps), continuing at policy seq " + std::to_string(s->next_seq_) +
          (s->config_.priming.enabled() ? " after priming again" : ""));
  s->checkpoint();
  return s;
}

}  // namespace heave::session
