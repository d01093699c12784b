#include "state/recovery.hpp"

#include <system_error>

namespace dualpose::service {

Recovery::Recovery(const ServiceConfig& config, const dds::Participant& participant, const dds::TopicNames& names,
                   Pipeline& pipeline, AdmissionChain& admission, CatchUp& catch_up,
                   std::shared_ptr<spdlog::logger> log, std::function<void()> wake)
    : config_(config),
      participant_(participant),
      names_(names),
      pipeline_(pipeline),
      catch_up_(catch_up),
      log_(std::move(log)),
      wake_(std::move(wake)),
      gate_(!config.standby),
      period_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config.checkpoint_period_s))) {
  admission.add(replay_);
  // With a lease a primary may find an active instance at start and stand by too.
  if (config.standby || config.liveliness_lease_s > 0.0) admission.add(gate_);
}

std::size_t Recovery::restore(const std::vector<NamedState>& bodies, const char* from) {
  std::size_t restored = 0;
  for (const NamedState& b : bodies) {
    const std::optional<RestoreStatus> status = pipeline_.restore(b.body, b.state);
    if (!status || *status == RestoreStatus::Invalid) {
      log_->warn("{}: body \"{}\" not restored ({})", from, b.body, status ? to_string(*status) : "registry full");
      continue;
    }
    if (*status != RestoreStatus::Restored) log_->info("{}: body \"{}\" {}", from, b.body, to_string(*status));
    // A body that never integrated a sample (a start pose set, or only refused samples) holds no
    // sample a writer could send again.
    const BodyState& s = b.state.core;
    if (s.history > 0) replay_.expect(b.body, s.stamp_ns[s.history - 1], s.seq);
    ++restored;
  }
  return restored;
}

void Recovery::start() {
  if (!config_.checkpoint.empty()) {
    if (auto bodies = read_checkpoint(config_.checkpoint); bodies && config_.shard == ShardMode::Auto) {
      // A shard owns only some of these, and another shard may have published a newer state of
      // them while this one was down: the shard layer decides, body by body (shard/shard_coordinator.hpp).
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
  if (config_.shard == ShardMode::Auto) return;  // shards join each other instead (shard/shard_coordinator.hpp)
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
      gate_.close();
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
    wake_();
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
  gate_.open();
  publisher_.emplace(participant_, names_, config_.liveliness_lease_s);
  takeovers_.fetch_add(1, std::memory_order_relaxed);
  // Every body's latest pose at once, on every transport: the subscribers had the lost instance's.
  catch_up_.request_all();
  log_->warn("standby: the active instance's liveliness is lost: taking over ({} bodies)", pipeline_.bodies());
}

void Recovery::tick(Clock::time_point now) noexcept {
  try {
    bool took_over = false;
    if (!gate_.publishing() && active_lost_.exchange(false, std::memory_order_relaxed)) {
      become_active();
      took_over = true;
    }
    if (now < next_ && !took_over) return;
    next_ = std::max(next_ + period_, now);
    if (config_.checkpoint.empty() && !publisher_) return;
    // Every change of a body's state (a twist, a set pose, a restore, a body forgotten) moves
    // changes(): the same value means the last checkpoint holds everything.
    const std::uint64_t changes = pipeline_.changes();
    if (changes == written_changes_ && !took_over) return;
    written_changes_ = changes;
    const std::vector<NamedState> bodies = pipeline_.snapshot();
    if (publisher_)
      if (const std::size_t failed = publisher_->publish_all(bodies)) {
        state_write_failures_.fetch_add(failed, std::memory_order_relaxed);
        log_->warn("state topic: {} writes failed", failed);
      }
    if (!config_.checkpoint.empty()) write_checkpoint(bodies);
  } catch (const std::exception& e) {  // out of memory, or a state writer that could not be made
    log_->error("state: {}", e.what());
  }
}

void Recovery::write_checkpoint(const std::vector<NamedState>& bodies) {
  try {
    write_file_atomically(config_.checkpoint,
                          encode_checkpoint(bodies, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                        std::chrono::system_clock::now().time_since_epoch())
                                                        .count()));
    checkpoints_written_.fetch_add(1, std::memory_order_relaxed);
  } catch (const std::exception& e) {
    // The previous checkpoint stays whole; say so once in a while, not at every period.
    if (checkpoint_failures_.fetch_add(1, std::memory_order_relaxed) % 100 == 0)
      log_->error("checkpoint {} not written ({} failures so far): {}", config_.checkpoint,
                  checkpoint_failures_.load(std::memory_order_relaxed), e.what());
  }
}

void Recovery::shutdown() {
  if (config_.checkpoint.empty()) return;
  const std::vector<NamedState> bodies = pipeline_.snapshot();
  write_checkpoint(bodies);
  log_->info("checkpoint {}: {} bodies written at shutdown", config_.checkpoint, bodies.size());
}

void Recovery::add_counters(Counters& counters) const {
  replay_.add_counters(counters);
  counters.add("checkpoints_written", checkpoints_written_);
  counters.add("checkpoint_failures", checkpoint_failures_);
  counters.add("state_write_failures", state_write_failures_);
  counters.add("standby_takeovers", takeovers_);
  counters.add("standby", [this] { return gate_.publishing() ? 0 : 1; });
}

}  // namespace dualpose::service
