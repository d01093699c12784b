#include "shard/shard_coordinator.hpp"

#include "dds/convert.hpp"

#include <algorithm>
#include <array>
#include <cstring>

namespace dualpose::service {
namespace {

constexpr std::string_view kUserDataTag = "dualpose-shard:";

std::chrono::nanoseconds seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

/// How long a new instance listens before it joins: the others' discovery and state history
/// (a few leases), and at least two state periods so that the newest record of every body is
/// younger than the backlog's oldest twist.
double warm_up_s(const ServiceConfig& c) {
  return std::max({1.0, 4 * c.liveliness_lease_s, 3 * c.checkpoint_period_s});
}
/// What a take-over can need of the backlog: the twists since its body's newest record, written at
/// most a state period before the owner died, noticed a lease later; the warm-up, for the first
/// join; and a second of scheduling margin.
/// Twists are dropped from the backlog once a state record holds them (drop_recorded()); this
/// bounds what a body keeps when its records do not come (its owner is overloaded, or writes no
/// records). 30 s, or more for long periods and leases.
double backlog_window_s(const ServiceConfig& c) {
  return std::max(30.0, warm_up_s(c) + 2 * (c.checkpoint_period_s + c.liveliness_lease_s) + 1.0);
}
/// How long an inherited body waits for a state record that reaches back to its oldest kept twist:
/// a record is written every period and may be a lease late behind the liveliness loss that
/// started the take-over; and half a second of margin for a loaded machine.
double adopt_wait_s(const ServiceConfig& c) { return 2 * (c.checkpoint_period_s + c.liveliness_lease_s) + 0.5; }
/// A bound on one body's kept twists whatever its rate (memory: ~100 bytes each).
constexpr std::size_t kMaxKeptPerBody = 1 << 16;

}  // namespace

std::string shard_user_data(std::string_view instance) {
  std::string s(kUserDataTag);
  s += instance;
  return s;
}

std::string shard_of_user_data(std::string_view user_data) {
  if (user_data.size() <= kUserDataTag.size() || user_data.substr(0, kUserDataTag.size()) != kUserDataTag) return {};
  return std::string(user_data.substr(kUserDataTag.size()));
}

ShardCoordinator::ShardCoordinator(const ServiceConfig& config, const dds::Participant& participant,
                                   const dds::TopicNames& names, Pipeline& pipeline, AdmissionChain& admission,
                                   std::shared_ptr<spdlog::logger> log, std::function<void()> wake,
                                   std::vector<NamedState> fallback)
    : config_(config),
      participant_(participant),
      names_(names),
      pipeline_(pipeline),
      log_(std::move(log)),
      wake_(std::move(wake)),
      admission_(
          ShardMap(config.instance, {}), ShardBacklog(seconds(backlog_window_s(config)).count(), kMaxKeptPerBody),
          seconds(adopt_wait_s(config)).count(), [this](std::string_view body) { return mirrored(body); }, log_),
      topic_(
          dds::detail::create_topic(participant, dds::Wire<dualpose_msg_BodyStateRecord>::descriptor(), names.state())),
      join_at_(Clock::now() + seconds(warm_up_s(config))),
      period_(std::chrono::duration_cast<Clock::duration>(seconds(config.checkpoint_period_s))) {
  for (NamedState& s : fallback) fallback_.emplace(std::move(s.body), std::move(s.state));
  const dds::Listener on_names(this);
  dds_lset_data_available(on_names.get(), &ShardCoordinator::on_record);
  names_reader_ = dds::Entity(dds_create_reader(participant.get(), topic_.get(),
                                                dds::state_qos(config.liveliness_lease_s).get(), on_names.get()),
                              "dds_create_reader (shard state names)");
  const dds::Listener listener(this);
  dds_lset_liveliness_changed(listener.get(), &ShardCoordinator::on_liveliness);
  reader_ = dds::Entity(dds_create_reader(participant.get(), topic_.get(),
                                          dds::state_qos(config.liveliness_lease_s).get(), listener.get()),
                        "dds_create_reader (shard state)");
  admission.add(admission_);
  pipeline_.keep_leaves();
  log_->info("shard \"{}\": listening {} s before joining (state of the other shards, and their twists)",
             config.instance, warm_up_s(config));
}

ShardCoordinator::~ShardCoordinator() {
  publisher_.reset();
  reader_.reset();  // no listener call after these
  names_reader_.reset();
}

void ShardCoordinator::on_liveliness(dds_entity_t, const dds_liveliness_changed_status_t status, void* arg) {
  auto& self = *static_cast<ShardCoordinator*>(arg);
  {
    // Cyclone calls this once per change, naming the writer: alive_count_change is +1 when it
    // became alive, -1 (with or without not_alive_count_change +1) when it stopped or went away.
    std::lock_guard lock(self.alive_mutex_);
    if (status.alive_count_change > 0)
      self.alive_[status.last_publication_handle] = true;
    else
      self.alive_[status.last_publication_handle] = false;
  }
  self.changed_.store(true, std::memory_order_relaxed);
  self.wake_();
}

std::vector<std::string> ShardCoordinator::members() {
  std::vector<dds_instance_handle_t> alive;
  {
    std::lock_guard lock(alive_mutex_);
    for (auto it = alive_.begin(); it != alive_.end();) {
      if (it->second) alive.push_back(it->first);
      it = it->second ? std::next(it) : alive_.erase(it);
    }
  }
  std::vector<std::string> out;
  if (joined()) out.push_back(config_.instance);
  for (const dds_instance_handle_t h : alive) {
    auto known = member_names_.find(h);
    if (known == member_names_.end()) {
      std::string name;
      if (dds_builtintopic_endpoint_t* e = dds_get_matched_publication_data(reader_.get(), h)) {
        void* data = nullptr;
        std::size_t size = 0;
        if (dds_qget_userdata(e->qos, &data, &size) && data != nullptr)
          name = shard_of_user_data(std::string_view(static_cast<const char*>(data), size));
        dds_free(data);
        dds_builtintopic_free_endpoint(e);
      } else {
        continue;  // gone already: its loss is the next event
      }
      known = member_names_.emplace(h, std::move(name)).first;
    }
    // A hot standby's active instance writes the topic without a shard's user data: not a member.
    if (!known->second.empty() && std::find(out.begin(), out.end(), known->second) == out.end())
      out.push_back(known->second);
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool ShardCoordinator::read_record(std::string_view body, dualpose_msg_BodyStateRecord& record) {
  dualpose_msg_BodyStateRecord key{};
  if (!dds::set_key(key.body, body)) return false;
  const dds_instance_handle_t h = dds_lookup_instance(reader_.get(), &key);
  if (h == DDS_HANDLE_NIL) return false;
  void* ptr = &record;
  dds_sample_info_t info{};
  // Read, not taken: the reader's cache is the mirror.
  return dds_read_instance(reader_.get(), &ptr, &info, 1, 1, h) == 1 && info.valid_data;
}

std::optional<TimelineSnapshot> ShardCoordinator::mirrored(std::string_view body) {
  std::optional<TimelineSnapshot> best;
  dualpose_msg_BodyStateRecord record{};
  NamedState s;
  if (read_record(body, record) && from_wire(record, s) == nullptr) best = std::move(s.state);
  if (const auto it = fallback_.find(std::string(body)); it != fallback_.end())
    if (!best || it->second.core.seq > best->core.seq) best = it->second;
  return best;
}

void ShardCoordinator::on_record(dds_entity_t reader, void* arg) {
  auto& self = *static_cast<ShardCoordinator*>(arg);
  // The bodies with a record, for take-overs of bodies that sent nothing lately, from a reader of
  // its own whose samples are taken: reading the mirror for its not-yet-read samples walks every
  // instance of it (Cyclone 0.10), at every record: quadratic in the bodies.
  constexpr std::size_t kBatch = 16;
  std::array<dualpose_msg_BodyStateRecord, kBatch> records;
  std::array<dds_sample_info_t, kBatch> infos;
  std::array<void*, kBatch> ptrs;
  for (std::size_t i = 0; i < kBatch; ++i) ptrs[i] = &records[i];
  for (;;) {
    const dds_return_t n = dds_take(reader, ptrs.data(), infos.data(), kBatch, kBatch);
    if (n <= 0) break;
    try {
      std::lock_guard lock(self.recorded_mutex_);
      for (dds_return_t i = 0; i < n; ++i)
        if (infos[static_cast<std::size_t>(i)].valid_data)
          self.recorded_.emplace(dds::key_view(records[static_cast<std::size_t>(i)].body));
    } catch (...) {  // out of memory: such a body is taken over at its next twist instead
    }
    if (static_cast<std::size_t>(n) < kBatch) break;
  }
}

std::vector<std::string> ShardCoordinator::mirrored_bodies() {
  std::vector<std::string> out;
  {
    std::lock_guard lock(recorded_mutex_);
    out.assign(recorded_.begin(), recorded_.end());
  }
  for (const auto& [name, s] : fallback_) out.push_back(name);
  return out;
}

void ShardCoordinator::rebalance(const char* why) {
  const std::vector<std::string> now = members();
  if (now == current_) return;
  current_ = now;
  const auto started = Clock::now();
  const Rebalance r = service::rebalance(pipeline_, admission_, ShardMap(config_.instance, now), mirrored_bodies());
  pipeline_.end_of_writes(steady_ns());  // the taken bodies' poses go out now, not with the next twist
  log_->info(
      "shard \"{}\": {}: members [{}]: {} bodies given up, {} taken over, {} waiting for their state ({:.1f} ms)",
      config_.instance, why, fmt::join(now, ","), r.moved_out, r.taken, r.waiting,
      std::chrono::duration<double, std::milli>(Clock::now() - started).count());
}

void ShardCoordinator::publish_states(bool all) {
  // Only the bodies that changed (an idle body's last record stays in every reader's cache), but
  // all of them at the end; and the records of the bodies that left.
  std::size_t failed = publisher_->write(pipeline_.snapshot(/*changed_only=*/!all));
  failed += publisher_->release(pipeline_.take_leaves());
  if (failed != 0) log_->warn("shard state topic: {} writes failed", failed);
}

std::optional<std::uint64_t> ShardCoordinator::recorded_seq(std::string_view body) {
  dualpose_msg_BodyStateRecord record{};
  if (!read_record(body, record)) return std::nullopt;
  return record.seq;
}

void ShardCoordinator::prune_backlog() {
  const std::vector<std::string> kept = admission_.kept_bodies();
  std::vector<std::pair<std::string, std::uint64_t>> records;
  for (const std::string& body : kept)
    if (const auto seq = recorded_seq(body)) records.emplace_back(body, *seq);
  admission_.prune(records, kept, steady_ns());
}

void ShardCoordinator::join_when_free(Clock::time_point now) {
  const std::vector<std::string> live = members();
  if (std::find(live.begin(), live.end(), config_.instance) != live.end()) {
    // Two publishers of the same bodies would give every subscriber two writers of each: wait.
    name_taken_.fetch_add(1, std::memory_order_relaxed);
    if (!name_taken_logged_)
      log_->error(
          "shard: another live instance is named \"{}\": not joining until the name is free (shard names must be "
          "unique, --instance)",
          config_.instance);
    name_taken_logged_ = true;
    return;
  }
  if (name_taken_logged_) log_->info("shard: the name \"{}\" is free now: joining", config_.instance);
  publisher_.emplace(participant_, names_, config_.liveliness_lease_s, shard_user_data(config_.instance));
  current_.clear();
  rebalance("joined");
  publish_states(false);
  next_state_ = now + period_;
}

void ShardCoordinator::tick(Clock::time_point now) noexcept {
  try {
    if (!joined() && now >= join_at_) join_when_free(now);
    if (changed_.exchange(false, std::memory_order_relaxed) && joined()) rebalance("members changed");
    if (const std::size_t n = pipeline_.take_over(admission_.waiting(), steady_ns())) {
      pipeline_.end_of_writes(steady_ns());
      log_->info("shard \"{}\": {} more bodies taken over (their state came, or the wait ended)", config_.instance, n);
    }
    if (joined() && now >= next_state_) {
      publish_states(false);
      next_state_ = std::max(next_state_ + period_, now);
    }
    if (now >= next_prune_) {  // the twists the others' records hold, and those past the window
      prune_backlog();
      next_prune_ = now + std::chrono::seconds(1);
    }
  } catch (const std::exception& e) {  // out of memory for the lists of names: the next tick tries again
    log_->error("shard: {}", e.what());
  }
  next_ = joined() ? std::min(next_state_, now + std::chrono::milliseconds(50))
                   : std::max(join_at_, now + std::chrono::milliseconds(50));
}

void ShardCoordinator::shutdown() {
  if (!publisher_) return;
  publish_states(true);
  // Deleting the writer tells the others at once (no lease to wait): they take these bodies over.
  publisher_.reset();
}

void ShardCoordinator::add_counters(Counters& counters) const {
  admission_.add_counters(counters);
  counters.add("shard_joins_put_off", name_taken_);
  counters.add("shard_members", [this] { return static_cast<std::uint64_t>(current_.size()); });
}

}  // namespace dualpose::service
