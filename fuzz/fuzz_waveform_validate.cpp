// libFuzzer target: Waveform construction, validate() and evaluation on any doubles (NaN,
// infinities, denormals, huge values) against limits inside the rig config's ranges.
// Invariants: every violation has a limit name and a message; validate() accepts only a
// well-formed waveform of finite inputs whose period and amplitude are within the limits, and
// whose sampled z, z-dot and z-ddot stay within the amplitude and the peak speed/acceleration it
// reported (which are within the limits); evaluation never returns a non-finite value.
#include "heave/common/waveform.hpp"

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using heave::Waveform;
  heave::fuzz::Bytes in(data, size);
  const bool raw = in.u8() & 1;  // raw bit patterns, or plausible values the learner might send
  Waveform::Params p{};
  for (double& v : p) v = raw ? in.f64() : in.in(-2.0, 2.0);
  const double period_s = raw ? in.f64() : in.in(0.0, 12.0);
  const double amplitude_m = raw ? in.f64() : in.in(-0.01, 0.1);
  heave::WaveformLimits lim;  // within firmware/src/config.cpp's [limits] ranges
  lim.max_amplitude_m = in.in(1e-4, 0.9);
  lim.max_speed_mps = in.in(1e-3, 20.0);
  lim.max_accel_mps2 = in.in(1e-3, 1e4);
  lim.min_period_s = in.in(0.01, 100.0);
  lim.max_period_s = in.in(lim.min_period_s, 100.0);

  const Waveform w(p, period_s, amplitude_m);
  const std::vector<heave::Violation> v = w.validate(lim);
  for (const heave::Violation& x : v) HEAVE_FUZZ_CHECK(!x.limit.empty() && !x.message.empty());
  for (int k = 0; k < 8; ++k) {  // any t, even non-finite, gives finite values
    const Waveform::State s = w.at(in.f64());
    HEAVE_FUZZ_CHECK(std::isfinite(s.z_m) && std::isfinite(s.zdot_mps) && std::isfinite(s.zddot_mps2));
  }
  if (!v.empty()) return 0;

  HEAVE_FUZZ_CHECK(w.well_formed());
  for (double x : p) HEAVE_FUZZ_CHECK(std::isfinite(x));
  HEAVE_FUZZ_CHECK(period_s >= lim.min_period_s && period_s <= lim.max_period_s);
  HEAVE_FUZZ_CHECK(amplitude_m > 0.0 && amplitude_m <= lim.max_amplitude_m);
  HEAVE_FUZZ_CHECK(w.peak_speed_mps() <= lim.max_speed_mps && w.peak_accel_mps2() <= lim.max_accel_mps2);
  constexpr double kRel = 1e-9;  // rounding of the sampled polynomial against the analytic peak
  // Below the normal range rounding is absolute, not relative: a subnormal amplitude (validate()
  // accepts any A > 0) comes out a few 4.9e-324 ulps over it. 1e-300 m is that slack, nothing more.
  constexpr double kAbsZ = 1e-300;
  constexpr int kSamples = 240;
  double peak_z = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const Waveform::State s = w.at(period_s * k / kSamples);
    peak_z = std::max(peak_z, std::abs(s.z_m));
    HEAVE_FUZZ_CHECK(std::abs(s.z_m) <= amplitude_m * (1 + kRel) + kAbsZ);
    HEAVE_FUZZ_CHECK(std::abs(s.zdot_mps) <= w.peak_speed_mps() * (1 + kRel) + 1e-15);
    HEAVE_FUZZ_CHECK(std::abs(s.zddot_mps2) <= w.peak_accel_mps2() * (1 + kRel) + 1e-12);
  }
  HEAVE_FUZZ_CHECK(peak_z > 0.0);  // an accepted waveform moves
  return 0;
}
