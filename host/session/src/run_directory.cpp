// The run directory: config as run, append-only LCM event log, CSVs, notes and atomic checkpoints.
#include "heave/session/run_directory.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>

#include "heave/common/clock.hpp"

namespace heave::session {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void fail_errno(const std::string& what, const fs::path& p) {
  throw RunDirError(what + " " + p.string() + ": " + std::strerror(errno));
}

void fsync_file(std::FILE* f, const fs::path& p) {
  if (std::fflush(f) != 0) fail_errno("cannot flush", p);
  if (::fsync(::fileno(f)) != 0) fail_errno("cannot fsync", p);
}

void fsync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) fail_errno("cannot open directory", dir);
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) fail_errno("cannot fsync directory", dir);
}

std::FILE* open_append(const fs::path& p, const char* header) {
  const bool existed = fs::exists(p) && fs::file_size(p) > 0;
  std::FILE* f = std::fopen(p.c_str(), "a");
  if (!f) fail_errno("cannot open", p);
  if (!existed && header) {
    std::fputs(header, f);
    std::fflush(f);
  }
  return f;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Length of the log's complete prefix: a record torn by a crash mid-write is dropped on resume.
std::uint64_t complete_log_length(const fs::path& p) {
  lcm::LogFile log(p.string(), "r");
  if (!log.good()) fail_errno("cannot read the event log", p);
  long end = 0;
  while (log.readNextEvent()) end = std::ftell(log.getFilePtr());
  return static_cast<std::uint64_t>(end);
}

template <typename Msg>
bool decode_into(const lcm::LogEvent& e, Msg& out) {
  return out.decode(e.data, 0, e.datalen) == e.datalen;
}

}  // namespace

const char* RunDirectory::flaps_csv_header() {
  return "flap,utime_us,run_id,rig_trial_index,policy_seq,reward,distance_m,work_J,tracking_rms_m,"
         "mean_rate_radps,period_s,rig_flags,use,weight\n";
}

const char* RunDirectory::trials_csv_header() {
  return "trial,last_flap,policy_seq,reward,flaps_used,reward_avg,best_reward,"
         "p1,p2,p3,p4,p5,mean1,mean2,mean3,mean4,mean5,mean_reward_est\n";
}

RunDirectory::RunDirectory(fs::path dir, LearnConfig config) : dir_(std::move(dir)), config_(std::move(config)) {
  channels_.policy = config_.link.policy_channel;
  channels_.command = config_.link.command_channel;
  channels_.trial = config_.link.trial_channel;
  channels_.status = config_.link.status_channel;
  channels_.raw = config_.link.raw_channel;
}

RunDirectory::~RunDirectory() {
  for (std::FILE* f : {flaps_, trials_, notes_})
    if (f) std::fclose(f);
  if (log_) {
    std::fflush(log_->getFilePtr());
    ::fsync(::fileno(log_->getFilePtr()));
  }
}

bool RunDirectory::never_started(const fs::path& dir) {
  return fs::exists(dir / kConfigFile) && !fs::exists(dir / kCheckpointFile);
}

std::unique_ptr<RunDirectory> RunDirectory::create(const fs::path& dir, const LearnConfig& config) {
  std::error_code ec;
  if (fs::exists(dir) && !fs::is_empty(dir)) {
    // A start that failed before its first policy left only the run's own files: start it anew
    // (docs/design.md §6.3). Anything else in the directory is somebody's and stays.
    const std::vector<std::string> own{kConfigFile, kLogFile, kFlapsCsv, kTrialsCsv, kNotesFile, kPriorFile};
    bool only_own = never_started(dir);
    for (const auto& e : fs::directory_iterator(dir))
      only_own = only_own && std::find(own.begin(), own.end(), e.path().filename().string()) != own.end();
    if (!only_own)
      throw RunDirError(dir.string() + ": already exists and is not empty (give a new directory, or --resume " +
                        dir.string() + " to continue that run)");
    for (const auto& f : own) fs::remove(dir / f, ec);
  }
  fs::create_directories(dir, ec);
  if (ec) throw RunDirError(dir.string() + ": cannot create the run directory: " + ec.message());
  std::unique_ptr<RunDirectory> rd(new RunDirectory(dir, config));
  {
    std::ofstream out(dir / kConfigFile);
    out << to_toml(config);
    if (!out) throw RunDirError((dir / kConfigFile).string() + ": cannot write the config");
  }
  rd->open_files(true);
  rd->note("run created, run_id " + std::to_string(config.run_id));
  return rd;
}

std::unique_ptr<RunDirectory> RunDirectory::open_existing(const fs::path& dir) {
  const fs::path cfg = dir / kConfigFile;
  if (!fs::exists(cfg))
    throw RunDirError(dir.string() + ": not a run directory (no " + kConfigFile +
                      "; give the --out directory of an earlier heave learn)");
  LearnConfig config = parse_config(read_text(cfg), cfg.string());
  std::unique_ptr<RunDirectory> rd(new RunDirectory(dir, config));
  const fs::path log = dir / kLogFile;
  if (fs::exists(log)) {
    const auto good = complete_log_length(log);
    if (good < fs::file_size(log)) {
      fs::resize_file(log, good);
      rd->open_files(false);
      rd->note("resume: dropped a torn record at the end of the event log (" + std::to_string(good) + " bytes kept)");
      return rd;
    }
  }
  rd->open_files(false);
  return rd;
}

void RunDirectory::open_files(bool fresh) {
  const fs::path log = dir_ / kLogFile;
  log_ = std::make_unique<lcm::LogFile>(log.string(), fresh ? "w" : "a");
  if (!log_->good()) fail_errno("cannot open the event log", log);
  flaps_ = open_append(dir_ / kFlapsCsv, flaps_csv_header());
  trials_ = open_append(dir_ / kTrialsCsv, trials_csv_header());
  notes_ = open_append(dir_ / kNotesFile, nullptr);
  if (fresh) fsync_dir(dir_);
}

void RunDirectory::write_event(const std::string& channel, const void* data, int size, bool sync) {
  lcm::LogEvent e;
  e.eventnum = 0;
  e.timestamp = heave::clock::wall_us();
  e.channel = channel;
  e.datalen = size;
  e.data = const_cast<void*>(data);
  if (log_->writeEvent(&e) != 0) fail_errno("cannot append to", dir_ / kLogFile);
  if (sync) fsync_file(log_->getFilePtr(), dir_ / kLogFile);
}

template <typename Msg>
static void encode_to(const Msg& m, std::vector<std::uint8_t>& buf) {
  buf.resize(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(buf.data(), 0, static_cast<int>(buf.size()));
}

void RunDirectory::log_policy(const heave::policy_t& m) {
  encode_to(m, buffer_);
  write_event(channels_.policy, buffer_.data(), static_cast<int>(buffer_.size()), false);
  std::fflush(log_->getFilePtr());
}

void RunDirectory::log_command(const heave::command_t& m) {
  encode_to(m, buffer_);
  write_event(channels_.command, buffer_.data(), static_cast<int>(buffer_.size()), false);
  std::fflush(log_->getFilePtr());
}

void RunDirectory::log_status(const heave::status_t& m) {
  encode_to(m, buffer_);
  write_event(channels_.status, buffer_.data(), static_cast<int>(buffer_.size()), false);
  std::fflush(log_->getFilePtr());
}

void RunDirectory::log_trial(const heave::trial_t& m) {
  encode_to(m, buffer_);
  write_event(channels_.trial, buffer_.data(), static_cast<int>(buffer_.size()), durable_);
  if (!durable_) std::fflush(log_->getFilePtr());
}

void RunDirectory::log_raw(const heave::raw_batch_t& m) {
  if (m.n <= 0) return;
  encode_to(m, buffer_);
  write_event(channels_.raw, buffer_.data(), static_cast<int>(buffer_.size()), false);
}

void RunDirectory::append_flap_row(const std::string& row) {
  std::fputs(row.c_str(), flaps_);
  std::fflush(flaps_);
}

void RunDirectory::append_trial_row(const std::string& row) {
  std::fputs(row.c_str(), trials_);
  std::fflush(trials_);
}

void RunDirectory::note(const std::string& text) {
  std::fprintf(notes_, "%lld %s\n", static_cast<long long>(heave::clock::wall_us()), text.c_str());
  std::fflush(notes_);
}

CsvMarks RunDirectory::csv_marks() const {
  std::fflush(flaps_);
  std::fflush(trials_);
  std::fflush(log_->getFilePtr());
  const long log_bytes = std::ftell(log_->getFilePtr());
  if (log_bytes < 0) fail_errno("cannot tell the length of", dir_ / kLogFile);
  return {fs::file_size(dir_ / kFlapsCsv), fs::file_size(dir_ / kTrialsCsv), static_cast<std::uint64_t>(log_bytes)};
}

void RunDirectory::truncate_csv(const CsvMarks& marks) {
  std::fflush(flaps_);
  std::fflush(trials_);
  // Files opened with "a" always write at the end, so truncating underneath them is safe.
  if (marks.flaps_bytes > 0 && marks.flaps_bytes <= fs::file_size(dir_ / kFlapsCsv))
    fs::resize_file(dir_ / kFlapsCsv, marks.flaps_bytes);
  if (marks.trials_bytes > 0 && marks.trials_bytes <= fs::file_size(dir_ / kTrialsCsv))
    fs::resize_file(dir_ / kTrialsCsv, marks.trials_bytes);
}

void RunDirectory::write_checkpoint(const std::string& text) { write_atomically(dir_ / kCheckpointFile, text); }

void RunDirectory::mark_finished(const FinishedMark& mark) {
  toml::table t{{"outcome", mark.outcome}, {"flaps", mark.flaps}};
  std::ostringstream os;
  os << "# heave learn: the run ended by itself; --resume DIR --flaps N (N > flaps) extends it.\n" << t << "\n";
  write_atomically(dir_ / kFinishedFile, os.str());
  note("finished: " + mark.outcome + " after " + std::to_string(mark.flaps) + " flaps");
}

void RunDirectory::write_prior(const std::string& toml_text) {
  write_atomically(dir_ / kPriorFile, toml_text);
  note("prior written to " + std::string(kPriorFile));
}

std::optional<FinishedMark> RunDirectory::finished() const {
  const fs::path p = dir_ / kFinishedFile;
  if (!fs::exists(p)) return std::nullopt;
  try {
    const toml::table t = toml::parse_file(p.string());
    return FinishedMark{t["outcome"].value_or(std::string("finished")), t["flaps"].value_or(std::int64_t{0})};
  } catch (const toml::parse_error& e) {
    throw RunDirError(p.string() + ": not valid TOML (" + std::string(e.description()) +
                      "); delete it to resume the run as unfinished");
  }
}

void RunDirectory::extend_budget(int max_flaps) {
  const int before = config_.stop.max_flaps;
  config_.stop.max_flaps = max_flaps;
  write_atomically(dir_ / kConfigFile, to_toml(config_));
  std::error_code ec;
  fs::remove(dir_ / kFinishedFile, ec);
  if (ec) throw RunDirError((dir_ / kFinishedFile).string() + ": cannot remove: " + ec.message());
  note("resume: flap budget " + std::to_string(before) + " -> " + std::to_string(max_flaps) + " (--flaps)");
}

std::int64_t RunDirectory::checkpoint_flaps() const {
  const auto text = read_checkpoint();
  if (!text) return 0;
  try {
    return toml::parse(*text)["session"]["flaps"].value_or(std::int64_t{0});
  } catch (const toml::parse_error& e) {
    throw RunDirError((dir_ / kCheckpointFile).string() + ": not valid TOML: " + std::string(e.description()));
  }
}

void RunDirectory::write_atomically(const fs::path& dst, const std::string& text) const {
  const fs::path tmp = dst.string() + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) fail_errno("cannot write", tmp);
  const bool wrote = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool synced = std::fflush(f) == 0 && (!durable_ || ::fsync(::fileno(f)) == 0);
  std::fclose(f);
  if (!wrote || !synced) fail_errno("cannot write", tmp);
  if (std::rename(tmp.c_str(), dst.c_str()) != 0) fail_errno("cannot rename into", dst);
  if (durable_) fsync_dir(dir_);
}

std::optional<std::string> RunDirectory::read_checkpoint() const {
  const fs::path p = dir_ / kCheckpointFile;
  if (!fs::exists(p)) return std::nullopt;
  return read_text(p);
}

std::vector<LoggedEvent> RunDirectory::read_log(const fs::path& log_path, const LogChannels& ch, std::uint64_t from) {
  std::vector<LoggedEvent> out;
  if (!fs::exists(log_path)) return out;
  lcm::LogFile log(log_path.string(), "r");
  if (!log.good()) fail_errno("cannot read the event log", log_path);
  if (from > fs::file_size(log_path))
    throw RunDirError(log_path.string() + ": the checkpoint marks " + std::to_string(from) +
                      " bytes but the log has only " + std::to_string(fs::file_size(log_path)) +
                      " (the log was cut after the checkpoint was written)");
  if (from > 0 && std::fseek(log.getFilePtr(), static_cast<long>(from), SEEK_SET) != 0)
    fail_errno("cannot seek in the event log", log_path);
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel == ch.raw) continue;
    LoggedEvent ev;
    ev.timestamp_us = e->timestamp;
    ev.channel = e->channel;
    bool ok = false;
    if (e->channel == ch.policy)
      ok = decode_into(*e, ev.policy), ev.kind = LoggedEvent::Kind::Policy;
    else if (e->channel == ch.trial)
      ok = decode_into(*e, ev.trial), ev.kind = LoggedEvent::Kind::Trial;
    else if (e->channel == ch.command)
      ok = decode_into(*e, ev.command), ev.kind = LoggedEvent::Kind::Command;
    else if (e->channel == ch.status)
      ok = decode_into(*e, ev.status), ev.kind = LoggedEvent::Kind::Status;
    if (!ok) ev.kind = LoggedEvent::Kind::Other;
    out.push_back(std::move(ev));
  }
  return out;
}

std::vector<heave::raw_sample_t> RunDirectory::read_raw(const fs::path& log_path, const std::string& channel,
                                                        long* malformed) {
  std::vector<heave::raw_sample_t> out;
  if (!fs::exists(log_path)) return out;
  lcm::LogFile log(log_path.string(), "r");
  if (!log.good()) fail_errno("cannot read the event log", log_path);
  heave::raw_batch_t batch;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel != channel) continue;
    bool ok = false;
    try {  // lcm-gen's decoder throws on a negative count
      ok = decode_into(*e, batch);
    } catch (const std::exception&) {
    }
    if (!ok) {
      if (malformed) ++*malformed;
      continue;
    }
    out.insert(out.end(), batch.samples.begin(), batch.samples.end());
  }
  return out;
}

}  // namespace heave::session
