// A learning run's directory (docs/design.md §6.3):
//   config.toml      the configuration as run
//   events.lcmlog    append-only LCM event log (lcm-logplayer / lcm-spy read it): every policy and
//                    command sent, every trial received, and the rig's status on every change
//   flaps.csv        one row per flap the rig reported, with how the session used it
//   trials.csv       one row per trial the learner was told, with the learner's mean after it
//   session.log      plain-text notes: gaps, faults, late policies, resume points
//   checkpoint.toml  session + learner state after the last trial, written tmp + fsync + rename
//   finished.toml    written when the run ended on its budget or convergence (not Ctrl-C, not a
//                    failure): --resume says so instead of moving the rig; --flaps N extends it
// A trial is written to the event log and fsync'ed before the learner sees it, so a crash can
// lose nothing the rig reported to us; resume() replays what the checkpoint had not absorbed.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "heave/command_t.hpp"
#include "heave/common/error.hpp"
#include "heave/policy_t.hpp"
#include "heave/raw_batch_t.hpp"
#include "heave/raw_sample_t.hpp"
#include "heave/session/config.hpp"
#include "heave/status_t.hpp"
#include "heave/trial_t.hpp"

namespace heave::session {

class RunDirError : public heave::Error {
 public:
  using heave::Error::Error;
};

// One event read back from events.lcmlog, decoded.
struct LoggedEvent {
  enum class Kind { Policy, Trial, Command, Status, Other } kind = Kind::Other;
  std::int64_t timestamp_us = 0;
  std::string channel;
  heave::policy_t policy;
  heave::trial_t trial;
  heave::command_t command;
  heave::status_t status;
};

struct LogChannels {
  std::string policy = "HEAVE_POLICY";
  std::string command = "HEAVE_COMMAND";
  std::string trial = "HEAVE_TRIAL";
  std::string status = "HEAVE_STATUS";
  std::string raw = "HEAVE_RAW";
};

// Sizes of the CSV files at a checkpoint: resume truncates to them so replayed trials are not
// written twice.
struct CsvMarks {
  std::uint64_t flaps_bytes = 0;
  std::uint64_t trials_bytes = 0;
  std::uint64_t log_bytes = 0;  // events.lcmlog's length: resume reads only what follows
};

// Why and after how many flaps a run ended by itself (finished.toml).
struct FinishedMark {
  std::string outcome;
  std::int64_t flaps = 0;
};

class RunDirectory {
 public:
  // Creates `dir` (it must not exist, be empty, or hold a run that never started) and writes config.toml.
  static std::unique_ptr<RunDirectory> create(const std::filesystem::path& dir, const LearnConfig& config);
  // A run directory whose run never sent a policy (a start that failed): config.toml, no checkpoint.
  static bool never_started(const std::filesystem::path& dir);
  // Opens an existing run for --resume: reads config.toml, drops a torn record at the log's tail.
  static std::unique_ptr<RunDirectory> open_existing(const std::filesystem::path& dir);
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  const std::filesystem::path& path() const { return dir_; }
  // Durable (default): trials and checkpoints are fsync'ed. Off for the in-process demo, where the
  // rig dies with the host anyway: still flushed, written in order and renamed atomically.
  void set_durable(bool durable) { durable_ = durable; }
  const LearnConfig& config() const { return config_; }

  // Event log. log_trial() returns only after the record is on disk (fflush + fsync).
  void log_policy(const heave::policy_t& m);
  void log_command(const heave::command_t& m);
  void log_status(const heave::status_t& m);
  void log_trial(const heave::trial_t& m);
  // Kept 1 kHz samples, one event (HEAVE_RAW carries raw_batch_t on the wire and in the log, so
  // lcm-logplayer and lcm-spy see one type per channel); nothing for an empty batch. Buffered, on
  // disk with the next trial's fsync (a crash loses at most a period).
  void log_raw(const heave::raw_batch_t& m);

  void append_flap_row(const std::string& csv_row);
  void append_trial_row(const std::string& csv_row);
  void note(const std::string& text);  // one line in session.log, flushed

  CsvMarks csv_marks() const;
  void truncate_csv(const CsvMarks& marks);

  // The end of a run (docs/design.md §6.3): finished.toml, read back by --resume; a new budget
  // (--resume --flaps N) rewrites config.toml's stop.max_flaps and removes the mark.
  void mark_finished(const FinishedMark& mark);
  // The model prior of a run started with one (docs/design.md §6.5): prior.toml, the whole solve
  // (config.toml's [prior] holds what the learner uses). Written once, before the first flap.
  void write_prior(const std::string& toml_text);
  std::optional<FinishedMark> finished() const;
  void extend_budget(int max_flaps);
  // Flaps of the budget run so far, from the checkpoint's [session] flaps (0 without a checkpoint).
  std::int64_t checkpoint_flaps() const;

  // Atomic checkpoint: write checkpoint.toml.tmp, fsync it, rename over checkpoint.toml, fsync dir.
  void write_checkpoint(const std::string& toml_text);
  std::optional<std::string> read_checkpoint() const;

  // Every complete event in events.lcmlog from byte `from` on (an earlier CsvMarks::log_bytes), in
  // order. Raw samples are skipped (not decoded, not returned): they are most of a long log.
  static std::vector<LoggedEvent> read_log(const std::filesystem::path& log_path, const LogChannels& ch = {},
                                           std::uint64_t from = 0);
  // Every raw sample logged on `channel`, in log order, unpacked from its batches; an event that
  // does not decode as raw_batch_t is skipped and counted in `*malformed` when given.
  static std::vector<heave::raw_sample_t> read_raw(const std::filesystem::path& log_path,
                                                   const std::string& channel = "HEAVE_RAW", long* malformed = nullptr);

  static constexpr const char* kConfigFile = "config.toml";
  static constexpr const char* kLogFile = "events.lcmlog";
  static constexpr const char* kFlapsCsv = "flaps.csv";
  static constexpr const char* kTrialsCsv = "trials.csv";
  static constexpr const char* kNotesFile = "session.log";
  static constexpr const char* kCheckpointFile = "checkpoint.toml";
  static constexpr const char* kFinishedFile = "finished.toml";
  static constexpr const char* kPriorFile = "prior.toml";

  static const char* flaps_csv_header();
  static const char* trials_csv_header();

 private:
  RunDirectory(std::filesystem::path dir, LearnConfig config);
  void open_files(bool fresh);
  void write_event(const std::string& channel, const void* data, int size, bool sync);
  void write_atomically(const std::filesystem::path& dst, const std::string& text) const;  // tmp, fsync, rename

  std::filesystem::path dir_;
  LearnConfig config_;
  LogChannels channels_;
  std::unique_ptr<lcm::LogFile> log_;
  std::FILE* flaps_ = nullptr;
  std::FILE* trials_ = nullptr;
  std::FILE* notes_ = nullptr;
  std::vector<std::uint8_t> buffer_;
  bool durable_ = true;
};

}  // namespace heave::session
