// FaultSpec::parse: the text form of heave-sim --fault.
#include <charconv>
#include <stdexcept>
#include <string>

#include "heave/sim/device_emulator.hpp"

namespace heave::sim {
namespace {

constexpr const char* kForms =
    "accepted items: drop=FRACTION (0..1), silence=linear|rotary|loadcell|drive, encoder-jump=T:COUNTS, "
    "overrange=T, drive-fault=T, sdo-abort=NODE:INDEX[:SUB] (hex), drive-disable=T, heartbeat-stop=NODE:T, "
    "emcy=NODE:T:CODE (hex) (NODE linear|rotary|loadcell|drive, T in simulated seconds >= 0), comma-separated";

double parse_number(std::string_view item, std::string_view text) {
  double v = 0.0;
  const auto* end = text.data() + text.size();
  const auto res = std::from_chars(text.data(), end, v);
  if (res.ec != std::errc{} || res.ptr != end || !(v == v))
    throw std::invalid_argument("--fault: '" + std::string(item) + "': '" + std::string(text) + "' is not a number; " +
                                kForms);
  return v;
}

double parse_time(std::string_view item, std::string_view text) {
  const double t = parse_number(item, text);
  if (t < 0.0) throw std::invalid_argument("--fault: '" + std::string(item) + "': time must be >= 0 s; " + kForms);
  return t;
}

heave::can::Node parse_node(std::string_view item, std::string_view v) {
  using heave::can::Node;
  if (v == "linear") return Node::LinearEncoder;
  if (v == "rotary") return Node::RotaryEncoder;
  if (v == "loadcell") return Node::LoadCell;
  if (v == "drive") return Node::Drive;
  throw std::invalid_argument("--fault: '" + std::string(item) + "': unknown device '" + std::string(v) +
                              "' (expected linear, rotary, loadcell or drive)");
}

std::uint32_t parse_hex(std::string_view item, std::string_view text, std::uint32_t max) {
  std::uint32_t v = 0;
  const auto* end = text.data() + text.size();
  const auto res = std::from_chars(text.data(), end, v, 16);
  if (text.empty() || res.ec != std::errc{} || res.ptr != end || v > max)
    throw std::invalid_argument("--fault: '" + std::string(item) + "': '" + std::string(text) +
                                "' is not a hexadecimal number up to " + std::to_string(max) + "; " + kForms);
  return v;
}

// The CANopen hooks: NODE:REST, REST split at ':' (docs/faults.md, heave-sim's fault hooks).
void apply_canopen_item(FaultSpec& spec, std::string_view item, std::string_view key, std::string_view value) {
  const auto colon = value.find(':');
  if (colon == std::string_view::npos)
    throw std::invalid_argument("--fault: '" + std::string(item) + "': expected " + std::string(key) + "=NODE:...; " +
                                kForms);
  const heave::can::Node node = parse_node(item, value.substr(0, colon));
  const std::string_view rest = value.substr(colon + 1);
  const auto c2 = rest.find(':');
  if (key == "sdo-abort") {
    spec.sdo_abort_node = node;
    spec.sdo_abort_index = static_cast<std::uint16_t>(parse_hex(item, rest.substr(0, c2), 0xFFFF));
    spec.sdo_abort_subindex =
        c2 == std::string_view::npos ? 0xFF : static_cast<std::uint8_t>(parse_hex(item, rest.substr(c2 + 1), 0xFF));
  } else if (key == "heartbeat-stop") {
    spec.heartbeat_stop_node = node;
    spec.heartbeat_stop_at_s = parse_time(item, rest);
  } else {
    if (c2 == std::string_view::npos)
      throw std::invalid_argument("--fault: '" + std::string(item) + "': expected emcy=NODE:T:CODE; " + kForms);
    spec.emcy_node = node;
    spec.emcy_at_s = parse_time(item, rest.substr(0, c2));
    spec.emcy_code = static_cast<std::uint16_t>(parse_hex(item, rest.substr(c2 + 1), 0xFFFF));
  }
}

void apply_item(FaultSpec& spec, std::string_view item) {
  const auto eq = item.find('=');
  if (eq == std::string_view::npos)
    throw std::invalid_argument("--fault: '" + std::string(item) + "' has no '='; " + kForms);
  const std::string_view key = item.substr(0, eq), value = item.substr(eq + 1);
  if (key == "drop") {
    spec.drop_fraction = parse_number(item, value);
    if (spec.drop_fraction < 0.0 || spec.drop_fraction > 1.0)
      throw std::invalid_argument("--fault: '" + std::string(item) + "': the fraction must be in [0, 1]");
  } else if (key == "silence") {
    spec.silent = parse_node(item, value);
  } else if (key == "encoder-jump") {
    const auto colon = value.find(':');
    if (colon == std::string_view::npos)
      throw std::invalid_argument("--fault: '" + std::string(item) + "': expected encoder-jump=T:COUNTS");
    spec.encoder_jump_at_s = parse_time(item, value.substr(0, colon));
    const double counts = parse_number(item, value.substr(colon + 1));
    if (counts != double(std::int32_t(counts)) || counts == 0.0)
      throw std::invalid_argument("--fault: '" + std::string(item) + "': COUNTS must be a non-zero integer");
    spec.encoder_jump_counts = std::int32_t(counts);
  } else if (key == "overrange") {
    spec.over_range_at_s = parse_time(item, value);
  } else if (key == "drive-fault") {
    spec.drive_fault_at_s = parse_time(item, value);
  } else if (key == "drive-disable") {
    spec.drive_disable_at_s = parse_time(item, value);
  } else if (key == "sdo-abort" || key == "heartbeat-stop" || key == "emcy") {
    apply_canopen_item(spec, item, key, value);
  } else {
    throw std::invalid_argument("--fault: unknown item '" + std::string(key) + "'; " + kForms);
  }
}

}  // namespace

FaultSpec FaultSpec::parse(std::string_view text) {
  FaultSpec spec;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    const auto item = text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (!item.empty()) apply_item(spec, item);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return spec;
}

}  // namespace heave::sim
