#include "recovery.hpp"

#include <system_error>

namespace dualpose::service {

std::vector<NamedState> snapshot_bodies(Pipeline& pipeline) {
  std::vector<NamedState> bodies;
  bodies.reserve(pipeline.bodies());
  pipeline.for_each_state([&](std::string_view name, const TimelineSnapshot& s) {
    if (s.core.history > 0) bodies.push_back(NamedState{std::string(name), s});  // started bodies only
  });
  return bodies;
}

Recovery::Recovery(const ServiceConfig& config, const dds::Participant& participant, const dds::TopicNames& names,
                   Pipeline& pipeline, StandbyGate& gate, std::shared_ptr<spdlog::logger> log, const Waker& waker)
    : config_(config),
      participant_(participant),
      names_(names),
      pipeline_(pipeline),
      log_(std::move(log)),
      waker_(waker),
      gate_(gate),
      period_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config.checkpoint_period_s))) {}

std::size_t Recovery::restore(const std::vector<NamedState>& bodies, const char* from) {
  std::size_t restored = 0;
  for (const NamedState& b : bodies) {
    const std::optional<RestoreStatus> status = pipeline_.restore(b.body, b.state);
    if (!status || *status == RestoreStatus::Invalid) {
      log_->warn("{}: body \"{}\" not restored ({})", from, b.body, status ? to_string(*status) : "registry full");
      continue;
    }
    if (*status != RestoreStatus::Restored) log_->info("{}: body \"{}\" {}", from, b.body, to_string(*status));
    const BodyState& s = b.state.core;
    replay_.expect(b.body, s.stamp_ns[s.history - 1], s.seq);
    ++restored;
  }
  return restored;
}

void Recovery::start() {
  if (!config_.checkpoint.empty()) {
    if (auto bodies = read_checkpoint(config_.checkpoint); bodies && config_.shard == ShardMode::Auto) {
      // A shard owns only some of these, and another shard may have published a newer state of
      // them while this one was down: the shard layer decides, body by body (service/shard.hpp).
      log_->info("checkpoint {}: {} bodies, kept for the shards to resume from", config_.checkpoint, bodies->size());
      shard_fallback_ = std::move(*bodies);
      return;
    } else if (bodies) {
      const std::size_t n = restore(*bodies, config_.checkpoint.c_str());
      log_->info("checkpoint {}: {} bodies restored; samples up to each body's state are skipped as replayed",
                 config_.checkpoint, n);
    } else {
      log_->info("checkpoint {}: no file yet, starting with no bodies", config_.checkpoint);
    }
  }
  const double lease = config_.liveliness_lease_s;
  if (config_.shard == ShardMode::Auto) return;  // shards join each other instead (service/shard.hpp)
  if (config_.standby) {
    // The active instance's discovery and history: a few leases, and at least 2 s.
    if (!follow(std::max(2.0, 10 * lease))) {
      log_->warn("standby: no active instance on {}: taking over now", names_.state());
      active_lost_.store(true, std::memory_order_relaxed);
    }
  } else if (lease > 0.0) {
    // A primary restarted after a failover finds the instance that took over alive: publishing
    // beside it would give every subscriber two writers of each body. It stands by instead.
    if (follow(std::max(0.5, 3 * lease))) {
      gate_.set_closed();
      log_->warn("an active instance is alive on {}: starting as a standby, not as a second publisher", names_.state());
    } else {
      follower_.reset();
      publisher_.emplace(participant_, names_, lease);
    }
  }
}

bool Recovery::follow(double wait_s) {
  follower_.emplace(participant_, names_, config_.liveliness_lease_s, [this] {
    active_lost_.store(true, std::memory_order_relaxed);
    waker_.wake();
  });
  const auto seconds = [](double s) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
  };
  std::size_t bad = 0;
  const auto bodies = follower_->sync(seconds(wait_s), seconds(2 * config_.checkpoint_period_s + 0.05), bad);
  if (!bodies) return false;
  const std::size_t n = restore(*bodies, "state topic");
  log_->info(
      "standby: {} bodies synced from the active instance ({} bad records); publishing nothing while it is alive "
      "(lease {} s)",
      n, bad, config_.liveliness_lease_s);
  return true;
}

void Recovery::become_active() {
  gate_.set_open();
  publisher_.emplace(participant_, names_, config_.liveliness_lease_s);
  log_->warn("standby: the active instance's liveliness is lost: taking over ({} bodies)", pipeline_.bodies());
}

bool Recovery::tick(Clock::time_point now) {
  bool took_over = false;
  if (!gate_.open() && active_lost_.exchange(false, std::memory_order_relaxed)) {
    become_active();
    took_over = true;
  }
  if (now < next_ && !took_over) return false;
  next_ = std::max(next_ + period_, now);
  if (config_.checkpoint.empty() && !publisher_) return took_over;
  // A twist changes a body; an expiry removes one, which the next checkpoint must not carry
  // (a restart would bring it back). Both only grow: their sum changes with either.
  const Stats& stats = pipeline_.stats();
  const std::uint64_t received =
      stats.twists_received.load(std::memory_order_relaxed) + stats.bodies_expired.load(std::memory_order_relaxed);
  if (received == last_received_ && !took_over) return took_over;  // nothing changed
  last_received_ = received;
  const std::vector<NamedState> bodies = snapshot_bodies(pipeline_);
  if (publisher_)
    if (const std::size_t failed = publisher_->publish(bodies)) log_->warn("state topic: {} writes failed", failed);
  if (!config_.checkpoint.empty()) write_checkpoint(bodies);
  return took_over;
}

void Recovery::write_checkpoint(const std::vector<NamedState>& bodies) {
  try {
    write_file_atomically(config_.checkpoint,
                          encode_checkpoint(bodies, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                        std::chrono::system_clock::now().time_since_epoch())
                                                        .count()));
  } catch (const std::exception& e) {
    // The previous checkpoint stays whole; say so once in a while, not at every period.
    if (checkpoint_failures_++ % 100 == 0)
      log_->error("checkpoint {} not written ({} failures so far): {}", config_.checkpoint, checkpoint_failures_,
                  e.what());
  }
}

void Recovery::shutdown() {
  if (config_.checkpoint.empty()) return;
  const std::vector<NamedState> bodies = snapshot_bodies(pipeline_);
  write_checkpoint(bodies);
  log_->info("checkpoint {}: {} bodies written at shutdown", config_.checkpoint, bodies.size());
}

}  // namespace dualpose::service
