#include "tt/dds/wait_loop.hpp"

#include <algorithm>

#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <spdlog/spdlog.h>

namespace tt::dds {
namespace fdds = eprosima::fastdds::dds;
using SteadyClock = std::chrono::steady_clock;

namespace {
// With nothing periodic the loop still wakes this often; harmless, and bounds the cost of any missed wake-up.
constexpr auto kIdleWake = std::chrono::milliseconds{500};
// How often the loop looks for starved readers (secure profile only; ReaderBase::heal_if_starved).
constexpr auto kHealCheck = std::chrono::milliseconds{250};

eprosima::fastrtps::Duration_t to_duration(std::chrono::nanoseconds t) {
  const auto ns = std::max<std::int64_t>(0, t.count());
  return eprosima::fastrtps::Duration_t{static_cast<std::int32_t>(ns / 1'000'000'000),
                          static_cast<std::uint32_t>(ns % 1'000'000'000)};
}
fdds::StatusMask mask_of(const fdds::StatusMask::MaskType& bits) {
  return fdds::StatusMask{static_cast<std::uint32_t>(bits.to_ulong())};
}
}  // namespace

WaitLoop::WaitLoop(ShutdownSignal& shutdown) : shutdown_{shutdown} {
  if (wait_set_.attach_condition(guard_) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("dds: could not attach the wait loop's guard condition");
  }
  // Runs on the signal watcher thread; GuardCondition is safe to trigger from any thread.
  shutdown_callback_ = shutdown_.add([this] { guard_.set_trigger_value(true); });
}

WaitLoop::~WaitLoop() {
  shutdown_.remove(shutdown_callback_);
  for (auto& entry : readers_) {
    wait_set_.detach_condition(entry.reader->status_condition());
    std::erase(entry.reader->loops_, this);
  }
  wait_set_.detach_condition(guard_);
}

void WaitLoop::forget(ReaderBase& reader) noexcept {
  auto it = std::find_if(readers_.begin(), readers_.end(), [&](const ReaderEntry& e) { return e.reader == &reader; });
  if (it == readers_.end()) return;
  wait_set_.detach_condition(reader.status_condition());
  readers_.erase(it);
}

void WaitLoop::repoint(ReaderBase& from, ReaderBase& to) noexcept {
  for (auto& entry : readers_) {
    if (entry.reader == &from) entry.reader = &to;
  }
}

void WaitLoop::detach_condition(ReaderBase& reader) noexcept { wait_set_.detach_condition(reader.status_condition()); }

void WaitLoop::attach_condition(ReaderBase& reader) noexcept {
  if (wait_set_.attach_condition(reader.status_condition()) != ReturnCode_t::RETCODE_OK) {
    spdlog::error("dds: could not attach the new reader of '{}' to the wait loop", reader.topic_name());
  }
  // Data that reached the new reader before this is not lost: its condition is still triggered, so the next
  // wait returns at once.
}

void WaitLoop::heal_starved_readers() {
  const auto now = SteadyClock::now();
  if (now < next_heal_check_) return;
  next_heal_check_ = now + kHealCheck;
  // Index loop: healing does not change readers_, but a reader's attachments, which spin_once reads afresh.
  for (std::size_t i = 0; i < readers_.size(); ++i) readers_[i].reader->heal_if_starved(now);
}

WaitLoop::ReaderEntry& WaitLoop::entry_for(ReaderBase& reader) {
  auto it = std::find_if(readers_.begin(), readers_.end(), [&](const ReaderEntry& e) { return e.reader == &reader; });
  if (it != readers_.end()) return *it;
  if (wait_set_.attach_condition(reader.status_condition()) != ReturnCode_t::RETCODE_OK) {
    throw DdsError("dds: could not attach the reader of '" + reader.topic_name() + "' to the wait loop");
  }
  readers_.push_back(ReaderEntry{&reader, fdds::StatusMask::none(), {}, {}});
  reader.loops_.push_back(this);
  return readers_.back();
}

void WaitLoop::on_data(ReaderBase& reader, std::function<void()> fn) {
  ReaderEntry& entry = entry_for(reader);
  entry.on_data = std::move(fn);
  entry.status_mask = mask_of(entry.status_mask | fdds::StatusMask::data_available());
  reader.status_condition().set_enabled_statuses(entry.status_mask);
}

void WaitLoop::on_status(ReaderBase& reader, fdds::StatusMask mask, std::function<void(fdds::StatusMask)> fn) {
  ReaderEntry& entry = entry_for(reader);
  entry.on_status = std::move(fn);
  entry.status_mask = mask_of(entry.status_mask | mask);
  reader.status_condition().set_enabled_statuses(entry.status_mask);
}

void WaitLoop::every(std::chrono::nanoseconds period, std::function<void()> fn) {
  if (period <= std::chrono::nanoseconds::zero()) throw std::invalid_argument("WaitLoop::every: period must be > 0");
  periodic_.push_back(Periodic{period, std::move(fn), SteadyClock::time_point::min()});
}

void WaitLoop::stop() noexcept {
  stop_.store(true);
  guard_.set_trigger_value(true);
}

bool WaitLoop::stopped() const noexcept { return stop_.load() || shutdown_.requested(); }

void WaitLoop::spin_once(SteadyClock::time_point wake_by) {
  fdds::ConditionSeq active;
  const auto timeout = wake_by - SteadyClock::now();
  // RETCODE_TIMEOUT is the normal way to reach the next periodic task.
  wait_set_.wait(active, to_duration(std::max(timeout, SteadyClock::duration::zero())));
  if (stopped()) return;

  for (std::size_t i = 0; i < readers_.size(); ++i) {
    ReaderEntry& entry = readers_[i];
    fdds::StatusCondition& condition = entry.reader->status_condition();
    if (std::find(active.begin(), active.end(), &condition) == active.end()) continue;
    const fdds::StatusMask changed = entry.reader->native().get_status_changes();
    const fdds::StatusMask status_changed =
        mask_of(changed & entry.status_mask & ~fdds::StatusMask::data_available());
    ReaderBase* const reader = entry.reader;
    if (entry.on_status && status_changed.any()) {
      reader->refresh_statuses(status_changed);
      entry.on_status(status_changed);
      // The callback may have destroyed a reader (which detaches itself); then `entry` is stale.
      if (i >= readers_.size() || readers_[i].reader != reader) continue;
    }
    // Called whenever the condition fired: taking from an empty reader is cheap, missing data is not.
    if (readers_[i].on_data) readers_[i].on_data();
    if (stopped()) return;
  }

  const auto now = SteadyClock::now();
  for (Periodic& p : periodic_) {
    if (now < p.next) continue;
    p.fn();
    p.next += p.period;
    if (p.next <= now) {
      const auto behind = (now - p.next) / p.period + 1;
      overruns_ += static_cast<std::uint64_t>(behind);
      p.next += behind * p.period;
    }
    if (stopped()) return;
  }
  heal_starved_readers();
}

bool WaitLoop::run_until(const std::function<bool()>& done, std::chrono::nanoseconds timeout) {
  const auto start = SteadyClock::now();
  const auto deadline = start + timeout;
  for (Periodic& p : periodic_) {
    if (p.next == SteadyClock::time_point::min()) p.next = start + p.period;
  }
  while (!(done && done()) && !stopped()) {
    const auto now = SteadyClock::now();
    if (now >= deadline) break;
    auto wake_by = std::min(deadline, now + kIdleWake);
    for (const Periodic& p : periodic_) wake_by = std::min(wake_by, p.next);
    spin_once(wake_by);
  }
  return done && done();
}

void WaitLoop::run() {
  run_until({}, std::chrono::nanoseconds::max() / 2);
}

}  // namespace tt::dds
