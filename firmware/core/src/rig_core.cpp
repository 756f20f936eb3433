// RigCore's tick: sample -> commands/policies -> safety -> director state -> control law -> frames.
#include "heave/rig/rig_core.hpp"

#include <algorithm>
#include <cmath>

#include "heave/canopen/nmt.hpp"

#include "rig_core_impl.hpp"

namespace heave::rig {

namespace {
constexpr std::int8_t to_int(RigState s) noexcept { return static_cast<std::int8_t>(s); }
}  // namespace

RigCore::Impl::Impl(const RigConfig& c)
    : cfg(c),
      drive_rpdo(DriveRpdoLayout::of(c)),
      drivers(c),
      safety(c),
      centering(c.centering, c.calibration, c.control.tick_period_s),
      law(c.control),
      reward(c.reward, c.control.tick_period_s),
      boot(c) {
  const double dt = c.control.tick_period_s;
  status_every = std::max<std::int64_t>(1, std::llround(1.0 / (c.link.status_rate_hz * dt)));
}

RewardSample RigCore::Impl::reward_sample(const Sample& s, double err) const noexcept {
  return RewardSample{
      s.xdot_mps, s.force_N, s.zdot_mps, s.rate_radps, err, last_saturated, s.answer_expected && !s.all_fresh};
}

// The drive's latched fault is not a reason to refuse CLEAR_FAULT: clearing it is what the fault
// reset after CLEAR_FAULT does (docs/faults.md).
bool RigCore::Impl::cause_cleared(const Sample& s) const noexcept {
  return s.all_fresh && !s.loadcell_over_range && !s.linear_signal_error && !s.rotary_signal_error;
}

void RigCore::Impl::fault(const FaultRecord& f) noexcept {
  if (director.on_fault(f)) {
    centering.abort();
    reward.stop();
    tables.clear();
    law.reset(0.0);
  }
}

void RigCore::Impl::apply_command(const CommandItem& c, const Sample& s, std::int64_t now_us) noexcept {
  using C = heave::command_t;
  const RigState before = director.state();
  if (c.command == C::CENTER && !contact) {
    // Sent before the devices answered (e.g. right at start-up): wait for first contact, for at
    // most heartbeat_timeout_s, then refuse.
    if (!center_waiting) center_waiting_since_us = now_us;
    center_waiting = true;
    center_command = c;
    return;
  }
  // A failed boot, or every device alive (heartbeats) with one no longer Operational (it rebooted
  // or was stopped), is cleared by booting again: nothing moves until every device is configured
  // and answering. Silent devices are a cause that stays: CLEAR_FAULT is refused.
  const bool reboot = c.command == C::CLEAR_FAULT && (boot.failed() || (!s.all_fresh && devices_restartable(now_us)));
  const CommandResult r = director.command(c.command, reboot || cause_cleared(s));
  if (!r.accepted) {
    refusal = r.refusal;
    refusal_event = event_counter.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const RigState after = director.state();
  if (c.command == C::CENTER && after == RigState::Centering) {
    centering.start();
    centred = false;
    run_id = c.run_id;
    law.reset(0.0, 0.0);
  } else if (c.command == C::START && before == RigState::Ready) {
    if (c.run_id != run_id) tables.clear();  // a policy of another run must not run in this one
    if (tables.has_pending() && tables.pending().run_id != c.run_id) tables.drop_pending();
    run_id = c.run_id;
    trial_index = 0;
    phase_ticks = 0;
    period_ticks = 0;
    reward.stop();
    // Every run starts from the first policy it is sent: forget the last run's active table, but
    // keep the pending one (the host loads it before START, e.g. after a controlled stop).
    if (tables.has_active()) {
      const bool keep = tables.has_pending();
      const PolicyEntry next = keep ? tables.pending() : PolicyEntry{};
      tables.clear();
      if (keep) tables.load(next);
    }
  } else if (c.command == C::CLEAR_FAULT && after == RigState::Idle && before != RigState::Idle) {
    safety.arm(now_us);
    tables.clear();
    drive.request_fault_reset();
    if (reboot) {
      boot.restart();
      boot_reported = false;
      contact = false;
    }
  } else if (after == RigState::Idle && before == RigState::Centering) {
    centering.abort();
  }
}

void RigCore::Impl::apply_commands(const Sample& s, std::int64_t now_us) noexcept {
  if (estop_request.exchange(false, std::memory_order_acq_rel)) {
    director.command(heave::command_t::ESTOP);  // drive disabled in this very tick
    estop_now = true;
    centering.abort();
    reward.stop();
    tables.clear();
  }
  CommandItem c;
  while (command_q.pop(c)) {
    last_host_us = now_us;
    if (c.command == heave::command_t::ESTOP) continue;  // handled through estop_request
    apply_command(c, s, now_us);
  }
}

void RigCore::Impl::take_policies(std::int64_t now_us) noexcept {
  PolicyEntry e;
  while (policy_q.pop(e)) {
    last_host_us = now_us;
    tables.load(e);
  }
}

void RigCore::Impl::start_period(const BoundaryOutcome& b, const Sample& s) noexcept {
  std::int32_t flags = 0;
  if (b.changed) flags |= std::int32_t{heave::trial_t::POLICY_CHANGED};
  if (b.late) flags |= std::int32_t{heave::trial_t::POLICY_LATE};
  if (b.transient) flags |= std::int32_t{heave::trial_t::TRANSIENT};
  const PolicyEntry& p = tables.active();
  period_ticks = std::llround(p.waveform.period_s() / cfg.control.tick_period_s);
  phase_ticks = 0;
  reward.begin(p.run_id, p.seq, flags);
  (void)s;
}

void RigCore::Impl::end_period(std::int64_t now_us) noexcept {
  heave::trial_t t = reward.finish();
  t.utime = now_us;
  t.trial_index = trial_index++;
  if (!trial_q.push(t)) dropped_trials.fetch_add(1, std::memory_order_relaxed);
  reward.stop();
}

ControlOutput RigCore::Impl::centering_step(const Sample& s) noexcept {
  const CenteringController::Output o = centering.update(s);
  if (centering.failed()) {
    fault(centering.failure());
    return ControlOutput{};
  }
  if (centering.done()) {
    drivers.set_centre_counts(centering.centre_raw_m() / cfg.calibration.linear_m_per_count);
    drivers.set_tare_counts(centering.tare_counts());
    centred = true;
    director.centering_done();
  }
  if (!o.enable) {
    law.reset(0.0, s.zdot_mps);
    return ControlOutput{};
  }
  if (!o.servo) return law.open_loop(o.torque_Nm);
  z_ref = o.z_ref_m;
  return law.update(o.z_ref_m, 0.0, 0.0, s.z_raw_m - centering.centre_raw_m(), s.zdot_mps);
}

ControlOutput RigCore::Impl::running_step(const Sample& s, std::int64_t now_us) noexcept {
  const double dt = cfg.control.tick_period_s;
  if (reward.active() && phase_ticks >= period_ticks) {
    // The boundary sample closes this period (and below opens the next).
    const heave::Waveform::State end = tables.active().waveform.at(double(period_ticks) * dt);
    reward.add(reward_sample(s, end.z_m - s.z_m));
    end_period(now_us);
    director.period_boundary();
    if (director.state() == RigState::Stopping) {
      ramp_ref = s.z_m;
      settled_ticks = 0;
      return stopping_step(s);
    }
    start_period(tables.at_boundary(), s);
  } else if (!reward.active()) {
    // RUNNING but no period under way: the first policy starts as soon as it is loaded.
    if (director.stop_pending()) {
      director.period_boundary();
      ramp_ref = s.z_m;
      settled_ticks = 0;
      return stopping_step(s);
    }
    if (!tables.has_pending()) {
      wants_policy.store(!director.stop_pending(), std::memory_order_relaxed);
      z_ref = 0.0;
      return law.update(0.0, 0.0, 0.0, s.z_m, s.zdot_mps);
    }
    start_period(tables.at_boundary(), s);
  }
  const heave::Waveform::State ref = tables.active().waveform.at(double(phase_ticks) * dt);
  z_ref = ref.z_m;
  reward.add(reward_sample(s, ref.z_m - s.z_m));
  ++phase_ticks;
  // A pending stop wants nothing more: a --wait-policy loop must not stall the stop.
  const bool near_boundary = 4 * (period_ticks - phase_ticks) <= period_ticks;
  wants_policy.store(!tables.has_pending() && !director.stop_pending() && near_boundary, std::memory_order_relaxed);
  return law.update(ref.z_m, ref.zdot_mps, ref.zddot_mps2, s.z_m, s.zdot_mps);
}

ControlOutput RigCore::Impl::stopping_step(const Sample& s) noexcept {
  const double step = cfg.control.ramp_speed_mps * cfg.control.tick_period_s;
  double v = 0.0;
  if (std::abs(ramp_ref) <= step) {
    ramp_ref = 0.0;
  } else {
    v = ramp_ref > 0 ? -cfg.control.ramp_speed_mps : cfg.control.ramp_speed_mps;
    ramp_ref += ramp_ref > 0 ? -step : step;
  }
  z_ref = ramp_ref;
  const bool still = ramp_ref == 0.0 && std::abs(s.z_m) < cfg.centering.settle_tolerance_m &&
                     std::abs(s.zdot_mps) < cfg.centering.settle_speed_mps;
  settled_ticks = still ? settled_ticks + 1 : 0;
  if (double(settled_ticks) * cfg.control.tick_period_s >= cfg.centering.settle_time_s) director.stop_settled();
  return law.update(ramp_ref, v, 0.0, s.z_m, s.zdot_mps);
}

ControlOutput RigCore::Impl::control(const Sample& s, std::int64_t now_us) noexcept {
  wants_policy.store(false, std::memory_order_relaxed);
  switch (director.state()) {
    case RigState::Centering:
      return centering_step(s);
    case RigState::Ready:
      z_ref = 0.0;
      return law.update(0.0, 0.0, 0.0, s.z_m, s.zdot_mps);
    case RigState::Running:
      return running_step(s, now_us);
    case RigState::Stopping:
      return stopping_step(s);
    default:
      z_ref = 0.0;
      law.reset(0.0, s.zdot_mps);
      return ControlOutput{};
  }
}

bool RigCore::Impl::devices_restartable(std::int64_t now_us) const noexcept {
  bool one_not_operational = false;
  for (int i = 0; i < kNumDevices; ++i) {
    const auto d = static_cast<Device>(i);
    const std::int64_t heard = drivers.last_heard_us(d);
    if (heard < 0 || double(now_us - heard) > cfg.safety.heartbeat_timeout_s * 1e6) return false;
    one_not_operational = one_not_operational || drivers.nmt_state(d) != 0x05;
  }
  return one_not_operational;
}

// A CENTER that came before every device answered waits at most heartbeat_timeout_s.
void RigCore::Impl::expire_center_wait(std::int64_t now_us) noexcept {
  if (!center_waiting || double(now_us - center_waiting_since_us) <= cfg.safety.heartbeat_timeout_s * 1e6) return;
  center_waiting = false;
  refusal =
      "CENTER refused: not every device has answered a SYNC (or finished its configuration at boot; check the bus URI "
      "and that the devices or heave-sim run)";
  refusal_event = event_counter.fetch_add(1, std::memory_order_relaxed);
}

// Before every device is configured (docs/can.md, "Boot sequence") the cycle runs the boot and
// answers the host; no SYNC, no PDO, the drive untouched.
void RigCore::Impl::boot_tick(const Sample& s, std::int64_t now_us, FrameOutbox& out) noexcept {
  boot.step(now_us, out);
  if (boot.failed() && !boot_reported) {
    boot_reported = true;
    const DeviceBoot::Failure& b = boot.failure();
    FaultRecord f{FaultCode::DeviceConfig, double(b.read), double(b.expected), tick_count, b.node};
    f.object_index = b.index;
    f.object_subindex = b.subindex;
    f.abort_code = b.abort_code;
    fault(f);
  }
  apply_commands(s, now_us);
  expire_center_wait(now_us);
  take_policies(now_us);
  if (shutdown_request.load(std::memory_order_relaxed)) director.shutdown();
  if (boot.done()) safety.arm(now_us);  // heartbeats are timed from the devices' start
  estop_now = false;
  publish(s, ControlOutput{}, now_us);
  drive_off.store(true, std::memory_order_release);
  answered.store(false, std::memory_order_relaxed);
}

// The drive's controlword for this tick and whether torque may flow (docs/can.md, "The drive").
std::uint16_t RigCore::Impl::drive_step(const Sample& s, bool want, bool& enable) noexcept {
  std::uint16_t cw = drive.step(s.drive_statusword, want, estop_now);
  if (drive.left_operation())
    fault(FaultRecord{FaultCode::DriveLeftOperation, double(s.drive_statusword), 0.0, tick_count,
                      static_cast<std::int32_t>(drive.state())});
  if (drive.gave_up() && !gave_up_reported)
    fault(
        FaultRecord{FaultCode::DriveFault, double(DriveControl::kMaxFaultResets), 0.0, tick_count, s.drive_fault_code});
  gave_up_reported = drive.gave_up();
  const RigState st = director.state();
  enable =
      director.drive_enabled() && !(st == RigState::Centering && centering.phase() == CenteringController::Phase::Tare);
  if (!enable && want && cw != heave::canopen::cia402::controlword::kQuickStop)
    cw = heave::canopen::cia402::controlword::kDisableVoltage;  // a fault this very tick
  enable = enable && drive.operation_enabled();
  return cw;
}

void RigCore::Impl::tick(std::int64_t now_us, FrameOutbox& out) noexcept {
  out.clear();
  if (!armed) {
    safety.arm(now_us);
    last_host_us = now_us;
    armed = true;
  }
  ++tick_count;
  const Sample s = drivers.take();
  if (!boot.done()) return boot_tick(s, now_us, out);
  if (!contact && s.all_fresh) {
    // Until every device has answered once (a bus or heave-sim started later), silence is not a
    // fault: nothing can move yet (CENTER is refused). From first contact on, it is.
    contact = true;
    safety.arm(now_us);
  }
  if (center_waiting && contact) {
    center_waiting = false;
    apply_command(center_command, s, now_us);
  }
  expire_center_wait(now_us);
  apply_commands(s, now_us);
  take_policies(now_us);
  if (shutdown_request.load(std::memory_order_relaxed)) director.shutdown();

  const RigState st = director.state();
  SafetyContext ctx;
  ctx.now_us = now_us;
  ctx.tick = tick_count;
  ctx.centred = centred && (st == RigState::Ready || st == RigState::Running || st == RigState::Stopping);
  ctx.drive_active = director.drive_enabled();
  ctx.saturated = last_saturated;
  ctx.running = st == RigState::Running;
  ctx.last_host_us = last_host_us;
  ctx.contact = contact;
  ctx.drive_resetting = drive.resetting();
  if (const FaultRecord f = safety.check(s, drivers.events(), drivers, ctx); f.code != FaultCode::None) fault(f);

  ControlOutput u = control(s, now_us);
  if (u.non_finite || !std::isfinite(u.torque_Nm)) {
    fault(Safety::non_finite(u.torque_Nm, tick_count));
    u = ControlOutput{};
  }
  const bool want =
      director.drive_enabled() && !(st == RigState::Centering && centering.phase() == CenteringController::Phase::Tare);
  bool enable = false;
  const std::uint16_t cw = drive_step(s, want, enable);
  if (!enable) u.torque_Nm = 0.0;
  last_saturated = u.saturated && enable;

  sync_counter = static_cast<std::uint8_t>(sync_counter % heave::canopen::kMaxSyncCounter + 1);
  out.push(encode_drive_rpdo(drive_rpdo, cw, u.torque_Nm));
  out.push(heave::canopen::make_sync(sync_counter));
  drivers.sync_sent();
  estop_now = false;

  publish(s, u, now_us);
  drive_off.store(!enable, std::memory_order_release);
  answered.store(false, std::memory_order_relaxed);
}

void RigCore::Impl::publish(const Sample& s, const ControlOutput& u, std::int64_t now_us) noexcept {
  const RigState st = director.state();
  state_now.store(to_int(st), std::memory_order_release);
  ticks_now.store(tick_count, std::memory_order_release);
  const std::int64_t seq = tables.has_active() ? tables.active().seq : -1;
  if (cfg.link.raw_samples) {
    heave::raw_sample_t r{};
    r.utime = now_us;
    r.tick = tick_count;
    r.state = to_int(st);
    r.policy_seq = seq;
    r.phase_s = reward.active() ? double(phase_ticks - 1) * cfg.control.tick_period_s : -1.0;
    r.z_m = s.z_m;
    r.z_ref_m = z_ref;
    r.zdot_mps = s.zdot_mps;
    r.angle_rad = s.angle_rad;
    r.xdot_mps = s.xdot_mps;
    r.force_N = s.force_N;
    r.torque_Nm = u.torque_Nm;
    if (!raw_q.push(r)) dropped_raw.fetch_add(1, std::memory_order_relaxed);
  }
  if (tick_count % status_every != 1 % status_every) return;
  StatusData d;
  d.utime = now_us;
  d.run_id = run_id;
  d.state = to_int(st);
  d.fault = director.fault();
  d.z_m = centred ? s.z_m : s.z_raw_m;
  d.z_ref_m = z_ref;
  d.angle_rad = s.angle_rad;
  d.rate_radps = s.rate_radps;
  d.force_N = s.force_N;
  d.torque_Nm = u.torque_Nm;
  d.policy_seq = seq;
  d.pending_seq = tables.has_pending() ? tables.pending().seq : -1;
  d.trial_index = trial_index;
  d.ticks = tick_count;
  d.lost_samples = safety.lost_total();
  d.refusal = refusal;
  d.refusal_event = refusal_event;
  status_buf.publish(d);  // the LCM side reads the newest
}

// ---------------------------------------------------------------------------------------------
RigCore::RigCore(const RigConfig& cfg) : impl_(std::make_unique<Impl>(cfg)) {}
RigCore::~RigCore() = default;

void RigCore::on_frame(const can_frame& f, std::int64_t rx_time_us) noexcept {
  if (impl_->boot.done())
    impl_->drivers.on_frame(f, rx_time_us);
  else
    impl_->boot.on_frame(f, rx_time_us);
}
void RigCore::tick(std::int64_t now_us, FrameOutbox& out) noexcept { impl_->tick(now_us, out); }
// Booting, the answers awaited are boot-ups and SDO responses; the cycle that ends the boot sent
// no SYNC, so nothing is awaited after it.
bool RigCore::all_answered() const noexcept {
  if (!impl_->boot.done()) return !impl_->boot.awaiting();
  return !impl_->drivers.sync_outstanding() || impl_->drivers.all_answered();
}
bool RigCore::booted() const noexcept { return impl_->boot.done(); }
void RigCore::request_shutdown() noexcept { impl_->shutdown_request.store(true, std::memory_order_release); }
bool RigCore::safe_to_exit() const noexcept {
  return impl_->shutdown_request.load(std::memory_order_acquire) && impl_->drive_off.load(std::memory_order_acquire);
}
bool RigCore::drive_disabled() const noexcept { return impl_->drive_off.load(std::memory_order_acquire); }
// A policy queued since the last tick ends a --wait-policy wait: only the next tick takes it and clears the flag.
bool RigCore::wants_next_policy() const noexcept {
  return impl_->wants_policy.load(std::memory_order_relaxed) && impl_->policy_q.size_approx() == 0;
}
std::int8_t RigCore::state() const noexcept { return impl_->state_now.load(std::memory_order_acquire); }
std::int64_t RigCore::ticks() const noexcept { return impl_->ticks_now.load(std::memory_order_acquire); }
std::int64_t RigCore::dropped_raw() const noexcept { return impl_->dropped_raw.load(std::memory_order_relaxed); }
std::int64_t RigCore::dropped_trials() const noexcept { return impl_->dropped_trials.load(std::memory_order_relaxed); }
std::size_t RigCore::trials_waiting() const noexcept { return impl_->trial_q.size_approx(); }
std::size_t RigCore::raw_waiting() const noexcept { return impl_->raw_q.size_approx(); }
std::size_t RigCore::raw_capacity() noexcept { return decltype(Impl::raw_q)::capacity(); }
bool RigCore::pop_trial(heave::trial_t& out) noexcept { return impl_->trial_q.pop(out); }
bool RigCore::pop_raw(heave::raw_sample_t& out) noexcept { return impl_->raw_q.pop(out); }
const RigConfig& RigCore::config() const noexcept { return impl_->cfg; }

}  // namespace heave::rig
