#include "common/transport/dds_transport.h"

#include <unistd.h>

#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/util/data_files.h"
#include "common/util/files.h"
#include "dds/dds.h"
#include "envelope.h"

namespace mndq {
namespace {

// Senders (instances) a reader keeps apart on the keyed topics (config, tables, stats).
constexpr int32_t kMaxSenders = 256;

// Both types have one C layout (their IDL differs in the key and the payload's bound), so one
// struct serves both.
static_assert(sizeof(mndq_Envelope) == sizeof(mndq_BatchEnvelope));
static_assert(offsetof(mndq_Envelope, payload) == offsetof(mndq_BatchEnvelope, payload));
static_assert(offsetof(mndq_Envelope, seq) == offsetof(mndq_BatchEnvelope, seq));
static_assert(offsetof(mndq_Envelope, sender) == offsetof(mndq_BatchEnvelope, sender));

// A participant's origin (Envelope::origin): its GUID, which it keeps when DDS loses and finds it
// again (a link down and up), folded into 64 bits.
uint64_t OriginOf(const dds_guid_t& guid) {
  const uint64_t h = Fnv1a64(absl::string_view(reinterpret_cast<const char*>(guid.v), 16));
  return h != 0 ? h : 1;
}

absl::Status DdsError(dds_return_t rc, absl::string_view what) {
  return absl::UnavailableError(absl::StrCat(what, ": ", dds_strretcode(rc < 0 ? -rc : rc)));
}

// Owns one dds_entity_t. Deleting a parent entity deletes this one too; a second delete of a
// gone handle only returns an error code, which is ignored.
class Entity {
 public:
  explicit Entity(dds_entity_t h = 0) : h_(h) {}
  ~Entity() {
    if (h_ > 0) dds_delete(h_);
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  dds_entity_t get() const { return h_; }

 private:
  dds_entity_t h_;
};

class Qos {
 public:
  explicit Qos(Topic topic) : q_(dds_create_qos()) {
    dds_qset_reliability(q_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    if (topic == Topic::kTransitions) {
      dds_qset_history(q_, DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_resource_limits(q_, kDdsTransitionsDepth, 1, kDdsTransitionsDepth);
    } else if (topic == Topic::kTableDeltas) {
      dds_qset_history(q_, DDS_HISTORY_KEEP_LAST, kTableDeltasDepth);
      dds_qset_resource_limits(q_, kMaxSenders * kTableDeltasDepth, kMaxSenders, kTableDeltasDepth);
    } else {
      dds_qset_history(q_, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q_, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_resource_limits(q_, kMaxSenders, kMaxSenders, 1);
    }
  }
  ~Qos() { dds_delete_qos(q_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  const dds_qos_t* get() const { return q_; }

 private:
  dds_qos_t* q_;
};

class DdsWriter : public Writer {
 public:
  // `publisher`: one of the writer's own (transitions: the actor's partition), deleted with it;
  // 0 when the writer uses the transport's.
  DdsWriter(dds_entity_t w, dds_entity_t publisher) : publisher_(publisher), w_(w) {}

  absl::Status Write(const Envelope& e, absl::Duration timeout) override {
    mndq_Envelope m;
    m.run_id = const_cast<char*>(e.run_id.c_str());
    m.sender = e.sender;
    m.seq = e.seq;
    m.payload._maximum = m.payload._length = static_cast<uint32_t>(e.payload.size());
    m.payload._buffer = reinterpret_cast<uint8_t*>(const_cast<char*>(e.payload.data()));
    m.payload._release = false;
    const absl::Time deadline = absl::Now() + timeout;
    absl::Time blocked_since;
    bool blocked = false;
    while (true) {
      const dds_return_t rc = dds_write(w_.get(), &m);
      if (rc == DDS_RETCODE_OK) break;
      // A reliable writer whose reader lags gives up after max_blocking_time and drops the
      // sample: retry it, and count the wait (DESIGN.md §8).
      if (rc != DDS_RETCODE_TIMEOUT) return DdsError(rc, "dds_write");
      if (!blocked) {
        blocked = true;
        blocked_since = absl::Now();
        ++blocked_writes_;
      }
      if (absl::Now() >= deadline) {
        blocked_time_ += absl::Now() - blocked_since;
        return absl::DeadlineExceededError("dds_write: reader did not catch up in time");
      }
    }
    if (blocked) blocked_time_ += absl::Now() - blocked_since;
    return absl::OkStatus();
  }
  uint64_t blocked_writes() const override { return blocked_writes_; }
  absl::Duration blocked_time() const override { return blocked_time_; }
  int MatchedReaders() const override {
    dds_publication_matched_status_t status;
    if (dds_get_publication_matched_status(w_.get(), &status) != DDS_RETCODE_OK) return 0;
    return static_cast<int>(status.current_count);
  }
  std::vector<uint64_t> MatchedReaderOrigins() override {
    std::vector<dds_instance_handle_t> readers(1024);
    const dds_return_t n = dds_get_matched_subscriptions(w_.get(), readers.data(), readers.size());
    std::vector<uint64_t> out;
    for (int i = 0; i < std::min<int>(std::max<int>(n, 0), static_cast<int>(readers.size())); ++i) {
      auto it = origins_.find(readers[i]);
      if (it == origins_.end()) {
        dds_builtintopic_endpoint_t* data = dds_get_matched_subscription_data(w_.get(), readers[i]);
        if (data == nullptr) continue;
        if (origins_.size() >= 4096) origins_.clear();
        it = origins_.emplace(readers[i], OriginOf(data->participant_key)).first;
        dds_builtintopic_free_endpoint(data);
      }
      out.push_back(it->second);
    }
    return out;
  }

 private:
  Entity publisher_;  // declared first: it goes last
  Entity w_;
  std::unordered_map<dds_instance_handle_t, uint64_t> origins_;  // of matched readers
  uint64_t blocked_writes_ = 0;
  absl::Duration blocked_time_;
};

class DdsReader : public Reader {
 public:
  // `run_id`: set for a reader of every actor's transitions, whose writers' partitions name the
  // actor they are for (Envelope::bound_sender).
  DdsReader(dds_entity_t participant, dds_entity_t r, std::optional<std::string> run_id)
      : run_id_(std::move(run_id)),
        r_(r),
        condition_(dds_create_readcondition(r, DDS_ANY_STATE)),
        waitset_(dds_create_waitset(participant)) {
    dds_waitset_attach(waitset_.get(), condition_.get(), 0);
  }

  absl::StatusOr<int> Take(std::vector<Envelope>* out, int max) override {
    constexpr int kChunk = 32;
    int total = 0;
    while (total < max) {
      void* samples[kChunk] = {nullptr};
      dds_sample_info_t infos[kChunk];
      const int want = std::min(kChunk, max - total);
      const dds_return_t n = dds_take(r_.get(), samples, infos, want, want);
      if (n < 0) return DdsError(n, "dds_take");
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* m = static_cast<const mndq_Envelope*>(samples[i]);
        Envelope e;
        e.run_id = m->run_id != nullptr ? m->run_id : "";
        e.sender = m->sender;
        e.seq = m->seq;
        const MatchedWriter& w = WriterOf(infos[i].publication_handle);
        e.origin = w.origin;
        e.bound_sender = w.bound_sender;
        e.skipped = Skip(e.origin);
        if (!e.skipped) {
          e.payload.assign(reinterpret_cast<const char*>(m->payload._buffer), m->payload._length);
        }
        out->push_back(std::move(e));
        ++total;
      }
      if (n > 0) dds_return_loan(r_.get(), samples, n);
      if (n < want) break;
    }
    return total;
  }

  bool Wait(absl::Duration timeout) override {
    const dds_return_t n =
        dds_waitset_wait(waitset_.get(), nullptr, 0, absl::ToInt64Nanoseconds(timeout));
    return n > 0;
  }

  bool OriginAlive(uint64_t origin) override {
    if (origin == 0) return false;
    // Asked for the same live origin over and over (an actor, before each batch): DDS's answer
    // holds for a while, as liveliness is only known to its lease (3 s) anyway.
    const absl::Time now = absl::Now();
    if (origin == alive_origin_ && now - alive_at_ < kAliveFor) return true;
    // Room for every writer DDS matches on the topic (its participants are bounded by the
    // configuration's participant indices, each with a few writers).
    matched_.resize(1024);
    const dds_return_t n = dds_get_matched_publications(r_.get(), matched_.data(), matched_.size());
    if (n < 0) return false;
    for (int i = 0; i < std::min<int>(n, static_cast<int>(matched_.size())); ++i) {
      if (WriterOf(matched_[i]).origin == origin) {
        alive_origin_ = origin;
        alive_at_ = now;
        return true;
      }
    }
    return false;
  }

 private:
  struct MatchedWriter {
    uint64_t origin = 0;  // 0: gone before it was asked
    std::optional<uint32_t> bound_sender = std::nullopt;
  };

  // What DDS says of a matched writer: its participant (its GUID, OriginOf) and, on the
  // transitions topic, the actor its partitions name. Asked once per writer, then remembered
  // while the writer is known.
  const MatchedWriter& WriterOf(dds_instance_handle_t handle) {
    if (auto it = writers_.find(handle); it != writers_.end()) return it->second;
    static const MatchedWriter kGone;
    dds_builtintopic_endpoint_t* data = dds_get_matched_publication_data(r_.get(), handle);
    if (data == nullptr) return kGone;
    MatchedWriter w{.origin = OriginOf(data->participant_key)};
    if (run_id_.has_value()) w.bound_sender = BoundSender(data->qos);
    dds_builtintopic_free_endpoint(data);
    // Writers come and go: forget them all now and then (they are asked again).
    if (writers_.size() >= 4096) writers_.clear();
    return writers_.emplace(handle, w).first->second;
  }

  // The one actor whose partition (ActorPartition) the writer's partitions name, else
  // kLearnerSender (none, several, or a wildcard that matched ours).
  uint32_t BoundSender(const dds_qos_t* qos) const {
    uint32_t n = 0;
    char** names = nullptr;
    if (qos == nullptr || !dds_qget_partition(qos, &n, &names)) return kLearnerSender;
    std::optional<uint32_t> actor;
    bool one = true;
    for (uint32_t i = 0; i < n; ++i) {
      const std::optional<uint32_t> a = ActorOfPartition(*run_id_, names[i]);
      one &= a.has_value() && (!actor.has_value() || *actor == *a);
      if (a.has_value()) actor = a;
      dds_free(names[i]);
    }
    dds_free(names);
    return one && actor.has_value() ? *actor : kLearnerSender;
  }

  const std::optional<std::string> run_id_;
  // Declared so that the waitset and condition go before the reader.
  Entity r_;
  Entity condition_;
  Entity waitset_;
  std::unordered_map<dds_instance_handle_t, MatchedWriter> writers_;
  static constexpr absl::Duration kAliveFor = absl::Milliseconds(100);
  std::vector<dds_instance_handle_t> matched_;  // scratch of OriginAlive
  uint64_t alive_origin_ = 0;                   // found alive at alive_at_
  absl::Time alive_at_;
};

// A publisher or subscriber of `participant` in the one partition `partition`.
dds_entity_t CreateInPartition(dds_entity_t participant, const std::string& partition,
                               bool publisher) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_partition1(qos, partition.c_str());
  const dds_entity_t e = publisher ? dds_create_publisher(participant, qos, nullptr)
                                   : dds_create_subscriber(participant, qos, nullptr);
  dds_delete_qos(qos);
  return e;
}

}  // namespace

absl::StatusOr<std::string> UseProjectDdsConfig() {
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') {
    return std::string(uri);
  }
  absl::StatusOr<std::filesystem::path> path = FindDataFile("cyclonedds.xml");
  if (!path.ok()) {
    return absl::NotFoundError(absl::StrCat(path.status().message(),
                                            "; set CYCLONEDDS_URI to a Cyclone DDS configuration"));
  }
  std::error_code ec;
  const std::string uri = "file://" + std::filesystem::canonical(*path, ec).string();
  setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  return uri;
}

absl::StatusOr<std::unique_ptr<DdsTransport>> DdsTransport::Create(uint32_t domain,
                                                                   const std::string& run_id) {
  if (absl::Status s = ValidateDdsDomain(domain); !s.ok()) return s;
  if (absl::StatusOr<std::string> config = UseProjectDdsConfig(); !config.ok()) {
    return config.status();
  }
  std::unique_ptr<DdsTransport> t(new DdsTransport(domain, run_id));
  t->participant_ = dds_create_participant(domain, nullptr, nullptr);
  if (t->participant_ < 0) {
    const dds_return_t rc = t->participant_;
    t->participant_ = 0;
    return DdsError(rc, absl::StrCat("dds_create_participant on domain ", domain,
                                     " (configuration: ", std::getenv("CYCLONEDDS_URI"), ")"));
  }
  t->publisher_ = CreateInPartition(t->participant_, run_id, true);
  if (t->publisher_ < 0) return DdsError(t->publisher_, "dds_create_publisher");
  t->subscriber_ = CreateInPartition(t->participant_, run_id, false);
  if (t->subscriber_ < 0) return DdsError(t->subscriber_, "dds_create_subscriber");
  return t;
}

DdsTransport::~DdsTransport() {
  if (participant_ > 0) dds_delete(participant_);
}

absl::StatusOr<int32_t> DdsTransport::GetTopic(Topic topic) {
  int32_t& t = topics_[static_cast<int>(topic)];
  if (t > 0) return t;
  t = dds_create_topic(
      participant_, topic == Topic::kTransitions ? &mndq_BatchEnvelope_desc : &mndq_Envelope_desc,
      TopicName(topic), nullptr, nullptr);
  if (t < 0) {
    const dds_return_t rc = t;
    t = 0;
    return DdsError(rc, absl::StrCat("dds_create_topic ", TopicName(topic)));
  }
  return t;
}

absl::StatusOr<std::unique_ptr<Writer>> DdsTransport::CreateWriter(Topic topic) {
  if (topic == Topic::kTransitions) {
    return absl::InvalidArgumentError(
        "a transitions writer is an actor's: CreateTransitionsWriter");
  }
  absl::StatusOr<int32_t> t = GetTopic(topic);
  if (!t.ok()) return t.status();
  const Qos qos(topic);
  const dds_entity_t w = dds_create_writer(publisher_, *t, qos.get(), nullptr);
  if (w < 0) return DdsError(w, "dds_create_writer");
  return std::make_unique<DdsWriter>(w, 0);
}

absl::StatusOr<std::unique_ptr<Writer>> DdsTransport::CreateTransitionsWriter(uint32_t actor_id) {
  absl::StatusOr<int32_t> t = GetTopic(Topic::kTransitions);
  if (!t.ok()) return t.status();
  const std::string partition = ActorPartition(run_id_, actor_id);
  const dds_entity_t publisher = CreateInPartition(participant_, partition, true);
  if (publisher < 0) return DdsError(publisher, "dds_create_publisher " + partition);
  const Qos qos(Topic::kTransitions);
  const dds_entity_t w = dds_create_writer(publisher, *t, qos.get(), nullptr);
  if (w < 0) {
    dds_delete(publisher);
    return DdsError(w, absl::StrCat("dds_create_writer ", TopicName(Topic::kTransitions),
                                    " in partition ", partition));
  }
  return std::make_unique<DdsWriter>(w, publisher);
}

absl::StatusOr<std::unique_ptr<Reader>> DdsTransport::CreateReader(Topic topic) {
  absl::StatusOr<int32_t> t = GetTopic(topic);
  if (!t.ok()) return t.status();
  const bool transitions = topic == Topic::kTransitions;
  if (transitions && actors_subscriber_ == 0) {
    // Every actor's partition of the run; a writer's own wildcard never matches it.
    const dds_entity_t s = CreateInPartition(participant_, AnyActorPartition(run_id_), false);
    if (s < 0) return DdsError(s, "dds_create_subscriber " + AnyActorPartition(run_id_));
    actors_subscriber_ = s;
  }
  const Qos qos(topic);
  const dds_entity_t r =
      dds_create_reader(transitions ? actors_subscriber_ : subscriber_, *t, qos.get(), nullptr);
  if (r < 0) return DdsError(r, "dds_create_reader");
  return std::make_unique<DdsReader>(participant_, r,
                                     transitions ? std::optional(run_id_) : std::nullopt);
}

absl::StatusOr<std::vector<RunOnDomain>> DdsTransport::ListRuns(absl::Duration wait) {
  const Entity reader(
      dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr));
  if (reader.get() < 0) return DdsError(reader.get(), "dds_create_reader DCPSPublication");
  absl::SleepFor(wait);  // discovery: remote participants' endpoints come within it
  std::map<std::string, std::set<uint64_t>> learners;   // run id -> participants
  std::map<std::string, std::set<uint32_t>> actor_ids;  // run id -> actor ids
  constexpr int kBatch = 64;
  void* samples[kBatch] = {};
  dds_sample_info_t infos[kBatch];
  while (true) {
    const dds_return_t n = dds_take(reader.get(), samples, infos, kBatch, kBatch);
    if (n <= 0) break;
    for (int i = 0; i < n; ++i) {
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      uint32_t count = 0;
      char** names = nullptr;
      // (A writer gone, as a learner killed: its instance is disposed.)
      if (!infos[i].valid_data || infos[i].instance_state != DDS_IST_ALIVE ||
          e->topic_name == nullptr || e->qos == nullptr ||
          !dds_qget_partition(e->qos, &count, &names)) {
        continue;
      }
      const std::string topic = e->topic_name;
      for (uint32_t k = 0; k < count; ++k) {
        const std::string partition = names[k];
        if (topic == TopicName(Topic::kConfig)) {
          learners[partition].insert(OriginOf(e->participant_key));
        } else if (const size_t at = partition.rfind(".actor-");
                   topic == TopicName(Topic::kTransitions) && at != std::string::npos) {
          const std::string run = partition.substr(0, at);
          if (std::optional<uint32_t> id = ActorOfPartition(run, partition)) {
            actor_ids[run].insert(*id);
          }
        }
        dds_free(names[k]);
      }
      dds_free(names);
    }
    dds_return_loan(reader.get(), samples, n);
  }
  std::vector<RunOnDomain> runs;
  for (const auto& [run, who] : learners) {
    const auto it = actor_ids.find(run);
    runs.push_back({.run_id = run,
                    .learners = static_cast<int>(who.size()),
                    .actors = it == actor_ids.end() ? 0 : static_cast<int>(it->second.size())});
  }
  return runs;
}

uint64_t DdsTransport::origin() const {
  dds_guid_t guid;
  return dds_get_guid(participant_, &guid) == DDS_RETCODE_OK ? OriginOf(guid) : 0;
}

std::string DdsTransport::Describe() const {
  return absl::StrCat("DDS domain ", domain_, ", run id ", run_id_, " (configuration ",
                      std::getenv("CYCLONEDDS_URI") ? std::getenv("CYCLONEDDS_URI") : "default",
                      ")");
}

}  // namespace mndq
