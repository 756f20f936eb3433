// Writes the seed corpora of the fuzz targets: fuzz_make_seeds OUT_DIR RIG_TOML
// (scripts/fuzz.sh --seeds runs it into fuzz/corpus/). Each seed is a valid, typical input of its
// target so the fuzzer starts from the paths the rig really takes, not from random bytes.
#include <linux/can.h>
#include <linux/can/error.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "heave/auth/auth.hpp"
#include "heave/command_t.hpp"
#include "heave/common/can_frames.hpp"
#include "heave/common/waveform.hpp"
#include "heave/policy_t.hpp"

namespace {

namespace fs = std::filesystem;
using Blob = std::vector<std::uint8_t>;
using namespace heave;

void put(Blob& b, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_f64(Blob& b, double d) {
  std::uint64_t v;
  std::memcpy(&v, &d, sizeof v);
  put(b, v, 8);
}
void write(const fs::path& dir, const std::string& name, const Blob& b) {
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}
Blob frame_bytes(const can_frame& f) {
  Blob b;
  put(b, f.can_id, 4);
  b.push_back(f.can_dlc);
  for (auto d : f.data) b.push_back(d);
  return b;
}
template <class Msg>
Blob lcm_bytes(const Msg& m) {
  Blob b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}
void append_message(Blob& b, const Blob& msg) {
  put(b, msg.size(), 2);
  b.insert(b.end(), msg.begin(), msg.end());
}

const auth::Key& key() {  // the fuzz targets' key (fuzz/link_world.hpp)
  static const auth::Key k = auth::parse_key_hex(std::string(64, 'c'));
  return k;
}

policy_t sine_policy(std::int64_t seq) {
  policy_t m{};
  m.utime = 1;
  m.run_id = 7;
  m.seq = seq;
  m.period_s = 1.0;
  m.amplitude_m = 0.03;
  m.num_params = 5;
  const auto p = Waveform::preset_params(Preset::Sine);
  m.params.assign(p.begin(), p.end());
  return m;
}
command_t command(std::int8_t code, std::int64_t seq) {
  command_t m{};
  m.utime = 1;
  m.run_id = 7;
  m.seq = seq;
  m.command = code;
  return m;
}

void can_seeds(const fs::path& d) {
  using namespace heave::can;
  // SYNC, heartbeat, EMCY, and a TPDO and an RPDO of the devices (CANopen's, decoded by heave::canopen:
  // here, frames every decoder of this target must refuse).
  can_frame tpdo{}, rpdo{};
  tpdo.can_id = 0x181;
  tpdo.can_dlc = 6;
  rpdo.can_id = 0x204;
  rpdo.can_dlc = 4;
  const can_frame frames[] = {encode(Sync{3}), tpdo, rpdo, encode(Heartbeat{Node::Drive, Heartbeat::kOperational}),
                              encode(Emergency{Node::Drive, 0x2310, 1, {}})};
  int i = 0;
  for (const can_frame& f : frames) {
    Blob b = frame_bytes(f);
    put_f64(b, 0.7);
    write(d, "frame" + std::to_string(i++), b);
  }
  can_frame e{};
  e.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF | CAN_ERR_CRTL;
  e.can_dlc = CAN_ERR_DLC;
  e.data[1] = CAN_ERR_CRTL_RX_OVERFLOW;
  write(d, "error_frame", frame_bytes(e));
}

void rig_frame_seeds(const fs::path& d) {
  // Ops of fuzz_rig_frames.cpp: 9 = ticks, 6 = command (code-1, seq mode), 2 = EMCY, 3 = error frame,
  // 5 = knob, 1 = PDO, 7 = policy.
  write(d, "center_and_tick", Blob{6, 0, 1, 9, 63, 9, 63, 9, 63, 9, 63});
  write(d, "emcy_while_centering", Blob{6, 0, 1, 9, 40, 2, 3, 0x10, 0x23, 1, 9, 10});
  write(d, "bus_off", Blob{6, 0, 1, 9, 20, 3, 0x40, 0, 0, 0, 9, 5});
  write(d, "silent_linear", Blob{6, 0, 1, 9, 20, 5, 0, 0, 60, 9, 63});
  write(d, "jump_pdo", Blob{6, 0, 1, 9, 20, 1, 1, 0, 0, 0, 0x40, 0, 0, 9, 5});
  write(d, "estop", Blob{6, 0, 1, 9, 20, 6, 3, 1, 9, 5});
  write(d, "policy", Blob{7, 1, 0, 0xff, 0x7f, 0x80, 0x80, 0x80, 0x20, 0xa0, 0x60, 0x30, 0x10, 9, 5});
}

void policy_seeds(const fs::path& d) {
  Blob plain{0};
  append_message(plain, lcm_bytes(sine_policy(1)));
  append_message(plain, lcm_bytes(sine_policy(2)));
  write(d, "unsigned_two", plain);
  policy_t s = sine_policy(1);
  auth::sign(s, key());
  Blob keyed{1};
  append_message(keyed, lcm_bytes(s));
  write(d, "signed_one", keyed);
  Blob host_signs{3};
  append_message(host_signs, lcm_bytes(sine_policy(1)));
  append_message(host_signs, lcm_bytes(sine_policy(1)));  // replay
  append_message(host_signs, lcm_bytes(sine_policy(2)));
  write(d, "host_signs_replay", host_signs);
  Blob garbage{0};
  append_message(garbage, Blob(40, 0xAB));
  write(d, "garbage", garbage);
}

void command_seeds(const fs::path& d) {
  Blob plain{0};
  for (auto [code, seq] : {std::pair{command_t::CENTER, 10},
                           {command_t::HEARTBEAT, 11},
                           {command_t::START, 12},
                           {command_t::ESTOP, 5},
                           {command_t::CLEAR_FAULT, 13}})
    append_message(plain, lcm_bytes(command(code, seq)));
  write(d, "unsigned_sequence", plain);
  command_t c = command(command_t::CENTER, 100);
  auth::sign(c, key());
  Blob keyed{1};
  append_message(keyed, lcm_bytes(c));
  append_message(keyed, lcm_bytes(command(command_t::STOP, 101)));  // unsigned: rejected
  write(d, "signed_then_unsigned", keyed);
  Blob host_signs{3};
  append_message(host_signs, lcm_bytes(command(command_t::CENTER, 100)));
  append_message(host_signs, lcm_bytes(command(command_t::CENTER, 100)));  // replay
  append_message(host_signs, lcm_bytes(command(command_t::ESTOP, 101)));
  write(d, "host_signs_replay_estop", host_signs);
}

void config_seeds(const fs::path& d, const std::string& rig_toml) {
  std::ifstream in(rig_toml);
  if (!in) throw std::runtime_error("cannot read " + rig_toml);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string t = ss.str();
  write(d, "rig.toml", Blob(t.begin(), t.end()));
  const std::string small = "[control]\nkp_Nm_per_m = 250.0\n[link]\nkey_file = \"rig.key\"\nraw_samples = false\n";
  write(d, "small.toml", Blob(small.begin(), small.end()));
  const std::string bad = "[limits]\nmax_amplitude_m = 0.07\n";  // above half the stroke
  write(d, "cross_field.toml", Blob(bad.begin(), bad.end()));
}

// heave learn's config (fuzz_learn_config): the shipped learn.toml, a small one, one that validate() refuses.
void learn_config_seeds(const fs::path& d, const std::string& learn_toml) {
  std::ifstream in(learn_toml);
  if (!in) throw std::runtime_error("cannot read " + learn_toml);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string t = ss.str();
  write(d, "learn.toml", Blob(t.begin(), t.end()));
  const std::string small =
      "[policy]\nstart = \"triangle\"\n[learner]\nbaseline = \"antithetic\"\nsigma = 0.1\n[stop]\nmax_flaps = 50\n"
      "[link]\nkey_file = \"rig.key\"\n";
  write(d, "small.toml", Blob(small.begin(), small.end()));
  const std::string bad = "[policy]\nperiod_s = 20.0\n";  // beyond the waveform limits' longest period
  write(d, "out_of_range.toml", Blob(bad.begin(), bad.end()));
}

void waveform_seeds(const fs::path& d) {
  Blob raw{1};
  for (double p : Waveform::preset_params(Preset::Sine)) put_f64(raw, p);
  put_f64(raw, 1.0);
  put_f64(raw, 0.03);
  for (int i = 0; i < 5; ++i) put(raw, 0x8000, 2);  // mid-range limits
  write(d, "sine_raw", raw);
  Blob nan = raw;
  std::memset(nan.data() + 1, 0xff, 8);  // p1 = NaN
  write(d, "nan_param", nan);
  Blob plausible{0};
  for (int i = 0; i < 7 + 5; ++i) put(plausible, 0x9000 + 0x0400 * i, 2);
  write(d, "plausible", plausible);
}

// Ops of fuzz_canopen_sdo.cpp: 0 upload (object, buffer), 1 download (object, length, bytes),
// 2 / 3 a frame to the server / client, 4 time passes (u16 us), 5 raw request bytes to the server.
void canopen_sdo_seeds(const fs::path& d) {
  write(d, "expedited_upload", Blob{0, 0, 4});
  write(d, "segmented_upload",
        Blob{0, 2, 64, 1, 2, 20, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 0, 2, 64});
  write(d, "expedited_download", Blob{1, 0, 4, 1, 2, 3, 4});
  write(d, "read_only_and_missing", Blob{1, 1, 2, 9, 9, 0, 3, 0x00, 0x30, 0x00, 4});
  write(d, "server_timeout", Blob{5, 0x21, 0x00, 0x21, 0x00, 20, 0, 0, 0, 4, 0xff, 0xff});
  write(d, "toggle_error", Blob{5, 0x21, 0x00, 0x21, 0x00, 14, 0, 0, 0, 5, 0x10, 1, 2, 3, 4, 5, 6, 7});
  write(d, "client_abort_frame", Blob{0, 2, 64, 3, 0, 0x80, 0x00, 0x21, 0x00, 0, 0, 0, 8});
}

// Selectors of fuzz_canopen_decoders.cpp: 0 statusword, 1 CiA 402 machines, 2 frame, 3 candump line.
void canopen_decoder_seeds(const fs::path& d) {
  write(d, "sw_operation_enabled", Blob{0, 0x37, 0x06});
  write(d, "sw_fault", Blob{0, 0x08, 0x02});
  write(d, "walk_fault_reset", Blob{1, 3, 1, 7, 7, 7, 7, 0, 0x10, 0x23, 1, 7, 7, 2, 7, 7, 7, 5, 7, 3, 7});
  const can_frame frames[] = {[] {
                                can_frame f{};
                                f.can_id = 0x084;
                                f.can_dlc = 8;
                                f.data[0] = 0x10;
                                f.data[1] = 0x23;
                                f.data[2] = 0x03;
                                return f;
                              }(),
                              [] {
                                can_frame f{};
                                f.can_id = 0x704;
                                f.can_dlc = 1;
                                f.data[0] = 0x05;
                                return f;
                              }(),
                              [] {
                                can_frame f{};
                                f.can_id = 0x000;
                                f.can_dlc = 2;
                                f.data[0] = 0x01;
                                f.data[1] = 0x04;
                                return f;
                              }()};
  int i = 0;
  for (const can_frame& f : frames) {
    Blob b{2};
    const Blob fb = frame_bytes(f);
    b.insert(b.end(), fb.begin(), fb.end());
    write(d, "frame" + std::to_string(i++), b);
  }
  for (const std::string line : {"(1700000000.123456) can0 123#DEADBEEF", "(1700000000.000001) vcan0 701#R",
                                 "(0000000001.500000) heave 01ABCDEF#00.11.22"}) {
    Blob b{3};
    b.insert(b.end(), line.begin(), line.end());
    write(d, "candump" + std::to_string(i++), b);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: fuzz_make_seeds OUT_DIR RIG_TOML LEARN_TOML (e.g. fuzz/corpus firmware/config/rig.toml "
                 "host/config/learn.toml)\n";
    return 2;
  }
  const fs::path out = argv[1];
  can_seeds(out / "fuzz_can_frames");
  rig_frame_seeds(out / "fuzz_rig_frames");
  policy_seeds(out / "fuzz_policy_handler");
  command_seeds(out / "fuzz_command_handler");
  config_seeds(out / "fuzz_rig_config", argv[2]);
  waveform_seeds(out / "fuzz_waveform_validate");
  learn_config_seeds(out / "fuzz_learn_config", argv[3]);
  canopen_sdo_seeds(out / "fuzz_canopen_sdo");
  canopen_decoder_seeds(out / "fuzz_canopen_decoders");
  std::cout << "seed corpora written under " << out << "\n";
  return 0;
}
