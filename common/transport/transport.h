// The transport between actors and the learner (DESIGN.md §8): five topics, one envelope,
// behind one small interface with two implementations, Cyclone DDS
// (common/transport/dds_transport.h) and in-process (common/transport/inproc_transport.h), which
// the contract tests check alike.
//
// Topic semantics, which both implementations keep:
//   transitions  reliable, keep-all, bounded: a writer blocks while a reader is full
//                (backpressure), it never drops. No per-sender state in the reader (DDS: the
//                topic has no key; in-process: a quota per sender).
//   config, tables, stats
//                reliable, keep-last 1 per sender, transient-local: a reader created late
//                still gets each sender's newest sample; a slow reader sees only the newest.
//   table_deltas reliable, keep-last kTableDeltasDepth per sender, volatile: a reader gets
//                what is written while it exists, and a slow one the newest kTableDeltasDepth
//                (a delta applies only after the one before it: common/wire/table_delta.h).
// Every topic is partitioned by the run id the transport was made for; each actor's
// transitions by its own partition of the run (ActorPartition).
#ifndef MNDQ_COMMON_TRANSPORT_TRANSPORT_H_
#define MNDQ_COMMON_TRANSPORT_TRANSPORT_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace mndq {

enum class Topic { kConfig, kTransitions, kTables, kStats, kTableDeltas };
inline constexpr Topic kAllTopics[] = {Topic::kConfig, Topic::kTransitions, Topic::kTables,
                                       Topic::kStats, Topic::kTableDeltas};
inline constexpr int kTableDeltasDepth = 32;
const char* TopicName(Topic topic);  // "mndq_config", "mndq_transitions", …

// Sender id of the learner; actors use their actor id.
inline constexpr uint32_t kLearnerSender = 0xFFFFFFFFu;
// Sender id of a standby learner's announcement on the config topic (mndq_learner --standby):
// the run's configuration under a key of its own, so that it never replaces the active
// learner's.
inline constexpr uint32_t kStandbySender = 0xFFFFFFFEu;

struct Envelope {
  std::string run_id;
  uint32_t sender = 0;
  uint64_t seq = 0;
  std::string payload;  // the topic's protobuf message, serialized
  // Set by the reader, never sent: the process (DDS participant) whose writer published the
  // envelope (DDS: its GUID folded into 64 bits, kept when a lost link comes back); 0 when not
  // known (a writer gone before its sample was read). Distinct processes have distinct
  // origins, and a sender cannot choose its own through DDS's API: the payload's ids can be
  // forged, this only by crafting DDS packets, which DDS Security prevents.
  uint64_t origin = 0;
  // Set by the reader: the payload was left unread because its origin is skipped
  // (Reader::SetSkip); `payload` is empty.
  bool skipped = false;
  // Set by the reader on the transitions topic: the actor the writer was created for
  // (Transport::CreateTransitionsWriter), as DDS names it, not the payload: the writer's
  // partition (ActorPartition), which with DDS Security only that actor's identity may publish
  // in. kLearnerSender when the writer's partitions name no single actor; unset when the
  // envelope was not read from a transport.
  std::optional<uint32_t> bound_sender = std::nullopt;
};

class Writer {
 public:
  virtual ~Writer() = default;
  // Delivers reliably. On the transitions topic it blocks while the reader is full, retrying
  // until `timeout` has passed, then returns DeadlineExceeded (and the sample is not sent).
  virtual absl::Status Write(const Envelope& envelope, absl::Duration timeout) = 0;
  // Writes that had to wait at least once (backpressure), and the total time spent waiting.
  virtual uint64_t blocked_writes() const = 0;
  virtual absl::Duration blocked_time() const = 0;
  // Readers of this topic (in this run) the writer is connected to; 0 when, for instance, the
  // learner is gone (DDS notices a crashed process after its lease).
  virtual int MatchedReaders() const = 0;
  // The processes (origins) of the readers matched now, at most 1024.
  virtual std::vector<uint64_t> MatchedReaderOrigins() = 0;
};

class Reader {
 public:
  virtual ~Reader() = default;
  // Appends up to `max` received envelopes to `out`, oldest first; returns how many.
  virtual absl::StatusOr<int> Take(std::vector<Envelope>* out, int max) = 0;
  // Waits until something can be taken or `timeout` passes; true if something can.
  virtual bool Wait(absl::Duration timeout) = 0;
  // Whether the process `origin` has a live writer on this topic now (DDS: a matched writer
  // of that participant; a crashed process stops being live after its lease, and a "yes" may
  // be up to 100 ms old).
  virtual bool OriginAlive(uint64_t origin) = 0;
  // Envelopes of the origins `skip` says true for are taken without their payload (skipped):
  // a sender the receiver has quarantined costs no copy of what it sends.
  void SetSkip(std::function<bool(uint64_t origin)> skip) { skip_ = std::move(skip); }

 protected:
  bool Skip(uint64_t origin) const { return skip_ && origin != 0 && skip_(origin); }

 private:
  std::function<bool(uint64_t)> skip_;
};

class Transport {
 public:
  virtual ~Transport() = default;
  // A writer of the config, tables or stats topic (transitions: CreateTransitionsWriter).
  virtual absl::StatusOr<std::unique_ptr<Writer>> CreateWriter(Topic topic) = 0;
  // A writer of the transitions topic for actor `actor_id`: its envelopes reach readers with
  // bound_sender = actor_id (DDS: the writer's partition is ActorPartition(run, actor_id)).
  virtual absl::StatusOr<std::unique_ptr<Writer>> CreateTransitionsWriter(uint32_t actor_id) = 0;
  virtual absl::StatusOr<std::unique_ptr<Reader>> CreateReader(Topic topic) = 0;
  // For messages: "DDS domain 0, run id X" or "in-process, run id X".
  virtual std::string Describe() const = 0;
  // The origin (Envelope::origin) this process's own writers have, as its readers see them.
  virtual uint64_t origin() const = 0;
};

}  // namespace mndq

#endif  // MNDQ_COMMON_TRANSPORT_TRANSPORT_H_
