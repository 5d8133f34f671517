// mndq_inject: publishes hostile envelopes on a run's real DDS topics (docs/security.md "Hostile
// input"), one kind at a time, to show that every receiver drops and counts them and goes on. It
// joins the run like any process (common/transport/dds_transport.h: the same topics, QoS and
// partition), reads the run's configuration first so that it can make messages that are wrong in
// one way only, then sends. A writer DDS refuses (DDS Security: a participant not allowed to
// publish on the topic) ends it with exit code 1 and a message saying so.
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/agent/episode.h"
#include "common/cli/cli.h"
#include "common/cli/run_address_flags.h"
#include "common/run/run_setup.h"
#include "common/transport/dds_transport.h"
#include "common/util/random.h"
#include "common/util/signals.h"
#include "common/wire/wire.h"
#include "dds/dds.h"
#include "envelope.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_string(topic, "", "transitions, tables, config, stats or table_deltas");
DEFINE_string(kind, "",
              "random truncated huge nan dims run_id schema replay flood; transitions only: "
              "impossible fake_episodes identities silence huge_valid; tables only: "
              "rogue_learner; participants (any topic): --count processes that each join the "
              "domain and stay for --seconds; passive_reader (transitions): a reliable keep-all "
              "reader with room for 1 sample that never reads, for --seconds");
DEFINE_double(seconds, 3, "send for at most this long");
DEFINE_int64(count, 200, "send at most this many messages; 0: no limit (flood: none unless given)");
DEFINE_int32(interval_ms, 5, "pause between messages (flood: none)");
DEFINE_int64(sender, -1,
             "the envelope's sender: an actor id, 4294967295 for the learner; -1: the topic's "
             "usual sender (the learner on tables, config and stats, actor 65535 on transitions)");
DEFINE_double(wait_s, 10, "wait this long for the run's configuration");

namespace mndq {
namespace {

constexpr const char* kKinds[] = {
    "random",  "truncated",  "huge",          "nan",          "dims",          "run_id",
    "schema",  "replay",     "flood",         "impossible",   "fake_episodes", "identities",
    "silence", "huge_valid", "rogue_learner", "participants", "passive_reader"};
// Kinds that only the transitions topic has: well-formed batches the learner's audit of the
// map refuses (learner/transition_audit.h), which a learner without it believed; another
// process's identity (silence); a valid batch far larger than any actor sends (huge_valid).
constexpr const char* kTransitionKinds[] = {"impossible", "fake_episodes", "identities",
                                            "silence",    "huge_valid",    "passive_reader"};
// A huge_valid batch: a real batch and an unknown field that make it as large as the
// transitions topic's type lets any writer send (kMaxBatchBytes, proto/envelope.idl); a 60 MB
// one, as issue 11's attacker sent, is refused by Cyclone's own writer now, and by every
// reader's deserialization (and MaxSampleSize above 65 MiB) when sent with another type.
constexpr size_t kHugeValidBytes = kMaxBatchBytes - 1024;
constexpr struct {
  const char* name;
  Topic topic;
} kTopics[] = {{"transitions", Topic::kTransitions},
               {"tables", Topic::kTables},
               {"config", Topic::kConfig},
               {"stats", Topic::kStats},
               {"table_deltas", Topic::kTableDeltas}};

// A field-4 length-delimited record claiming 2^32 − 1 bytes that never come: every message of
// the project has a field 4 (a packed array, a string or a sub-message), so a parser must
// refuse it without allocating what it claims.
std::string LengthLie() { return std::string("\x22\xff\xff\xff\xff\x0f\x01\x02", 8); }

// What the injector sends: a payload, and the sequence number for it (0: the next one).
struct Message {
  std::string payload;
  uint64_t seq = 0;
  std::string run_id{};              // empty: the run's
  std::optional<uint32_t> sender{};  // none: the plan's
};

class Injector {
 public:
  Injector(const proto::RunConfig& config, std::unique_ptr<RunSetup> setup, Topic topic,
           uint32_t sender)
      : config_(config), setup_(std::move(setup)), topic_(topic), sender_(sender) {
    std::random_device device;
    bytes_.seed((uint64_t{device()} << 32) ^ device());
    incarnation_ = bytes_();
  }

  // The i-th message (from 0) of `kind`.
  Message Make(const std::string& kind, uint64_t i) {
    if (kind == "random" || kind == "flood") return {.payload = RandomBytes()};
    if (kind == "truncated") {
      const std::string whole = Valid();
      return {.payload = whole.substr(0, 1 + bytes_() % (whole.size() - 1))};
    }
    if (kind == "huge") return {.payload = i % 10 == 9 ? Huge() : LengthLie()};
    if (kind == "nan") return {.payload = NonFinite(i)};
    if (kind == "dims") return {.payload = Dims(i)};
    if (kind == "run_id") return {.payload = Valid(), .run_id = config_run_id_ + "-not-this-run"};
    if (kind == "schema") return {.payload = Schema()};
    if (kind == "impossible") return {.payload = Impossible(i)};
    if (kind == "fake_episodes") return {.payload = FakeEpisodes()};
    if (kind == "identities") return Identity(i);
    if (kind == "silence") return Silence(i);
    if (kind == "huge_valid") return {.payload = HugeValid()};
    if (kind == "rogue_learner") return RogueTables(i);
    CHECK_EQ(kind, "replay");
    return Replay(i);
  }

  void set_run_id(const std::string& run_id) { config_run_id_ = run_id; }
  // What the run's newest snapshot said (silence, rogue_learner).
  void set_snapshot(const SnapshotInfo& info) { snapshot_ = info; }
  const RunSetup& setup() const { return *setup_; }

 private:
  std::string RandomBytes() {
    std::string s(1 + bytes_() % 2000, '\0');
    for (char& c : s) c = static_cast<char>(bytes_());
    return s;
  }

  // Real transitions: an episode of the run's environment on zero tables.
  std::vector<Transition> Transitions(size_t n) {
    std::vector<Transition> out;
    const AgentTables tables(setup_->layout());
    GridWorld env(setup_->terrain(), setup_->params(), Rng(bytes_(), 0, Stream::kEnvironment));
    Observer observer(setup_->variant().risk, setup_->risk_states());
    Rng rng(bytes_(), 0, Stream::kPolicy);
    while (out.size() < n) {
      RunEpisode(env, observer, setup_->policy(), tables, 1.0, rng,
                 [&](const Transition& t, const GridWorld&) {
                   out.push_back(t);
                   return out.size() < n;
                 });
    }
    return out;
  }
  EpisodeSummary Episode() {
    EpisodeSummary s;
    s.steps = 1;
    return s;
  }
  proto::TransitionBatch Batch(size_t n = 8) {
    proto::TransitionBatch b;
    b.ParseFromString(EncodeBatch(sender_, incarnation_, 1, Transitions(n), {Episode()}));
    return b;
  }
  proto::TableSnapshot Snapshot(uint64_t version) {
    proto::TableSnapshot s;
    s.ParseFromString(EncodeSnapshot(AgentTables(setup_->layout()), {.version = version}));
    return s;
  }
  // A delta from `version` - 1 to `version` that sets one row of the main table (of zeros).
  proto::TableDelta Delta(uint64_t version) {
    proto::TableDelta d;
    d.set_schema(kWireSchema);
    d.set_version(version);
    d.set_base_version(version - 1);
    proto::DeltaRows* rows = d.add_tables();
    rows->set_table(0);
    rows->add_rows(static_cast<uint32_t>(bytes_() % setup_->layout().NumStates()));
    for (int a = 0; a < setup_->layout().num_actions; ++a) rows->add_values(0);
    return d;
  }
  proto::Stats Stats() {
    proto::Stats s;
    s.set_schema(kWireSchema);
    s.set_run_id(config_run_id_);
    s.set_elapsed_s(1);
    return s;
  }

  // A message that every receiver accepts (the learner's tables and stats have version and
  // sequence numbers beyond what the run has reached only in the replay kind). Transitions:
  // real ones, without a record (no episode ends in them).
  std::string Valid() {
    switch (topic_) {
      case Topic::kTransitions: {
        proto::TransitionBatch b = Batch();
        b.clear_episodes();
        return b.SerializeAsString();
      }
      case Topic::kTables:
        return Snapshot(1).SerializeAsString();
      case Topic::kConfig:
        return config_.SerializeAsString();
      case Topic::kStats:
        return Stats().SerializeAsString();
      case Topic::kTableDeltas:
        return Delta(2).SerializeAsString();
    }
    return "";
  }

  std::string Huge() {
    switch (topic_) {
      case Topic::kTransitions:
        return Batch(kMaxBatchTransitions + 1).SerializeAsString();
      case Topic::kTables: {
        // Absurd counts. (A snapshot with kMaxAcks + 1 acknowledgements, about 400 kB, is
        // dropped too, but while they arrive the actor stops getting the learner's snapshots:
        // docs/security.md "Hostile input", open.)
        proto::TableSnapshot s = Snapshot(1);
        s.set_num_states(std::numeric_limits<int32_t>::max());
        s.set_num_tables(std::numeric_limits<int32_t>::max());
        return s.SerializeAsString();
      }
      case Topic::kConfig: {
        proto::RunConfig c = config_;
        // 64 Ki cells on one row (16 times kMaxMapCells), no robot. Small enough to cross
        // quickly: the actor keeps only the newest configuration sample, so a slow one would
        // be overwritten by the next length lie before the actor looks.
        c.set_map_text(std::string(1 << 16, '.'));
        return c.SerializeAsString();
      }
      case Topic::kStats: {
        proto::Stats s = Stats();
        // More actors than a learner lists (kMaxActors), in a message below kMaxStatsBytes: a
        // larger one is refused as decode before its counts are looked at.
        for (int i = 0; i <= kMaxActors; ++i) s.add_actors()->set_actor_id(i);
        return s.SerializeAsString();
      }
      case Topic::kTableDeltas: {
        // A million rows (8 MB) of a table with far fewer: refused when the first row past
        // the table is seen, before any value is looked at.
        proto::TableDelta d = Delta(2);
        proto::DeltaRows* rows = d.mutable_tables(0);
        rows->clear_rows();
        rows->clear_values();
        for (uint32_t r = 0; r < (1u << 20); ++r) rows->add_rows(r);
        rows->mutable_values()->Resize((1 << 20) * setup_->layout().num_actions, 0.0);
        return d.SerializeAsString();
      }
    }
    return "";
  }

  std::string NonFinite(uint64_t i) {
    const double bad = i % 2 ? std::numeric_limits<double>::quiet_NaN()
                             : (i % 4 ? -1 : 1) * std::numeric_limits<double>::infinity();
    switch (topic_) {
      case Topic::kTransitions: {
        proto::TransitionBatch b = Batch();
        if (i % 3 == 2) {
          b.set_blocked_s(bad);
        } else {
          b.mutable_episodes(0)->set_reward(bad);
        }
        return b.SerializeAsString();
      }
      case Topic::kTables: {
        proto::TableSnapshot s = Snapshot(1);
        (i % 3 == 2 ? s.mutable_risk() : s.mutable_main())->Set(bytes_() % 10, bad);
        return s.SerializeAsString();
      }
      case Topic::kConfig: {
        proto::RunConfig c = config_;
        (i % 2 ? c.mutable_params()->set_alpha(bad)
               : c.mutable_params()->set_collision_reward(bad));
        return c.SerializeAsString();
      }
      case Topic::kStats: {
        proto::Stats s = Stats();
        (i % 2 ? s.set_mean_reward(bad) : s.set_transitions_per_s(bad));
        return s.SerializeAsString();
      }
      case Topic::kTableDeltas: {
        proto::TableDelta d = Delta(2);
        d.mutable_tables(0)->set_values(bytes_() % setup_->layout().num_actions, bad);
        return d.SerializeAsString();
      }
    }
    return "";
  }

  // Wrong dimensions (even i) and indices out of range (odd i).
  std::string Dims(uint64_t i) {
    const TableLayout& layout = setup_->layout();
    switch (topic_) {
      case Topic::kTransitions: {
        proto::TransitionBatch b = Batch();
        if (i % 2 == 0) {
          b.add_cell(0);  // one array longer than the others
        } else if (i % 4 == 1) {
          b.set_cell(0, layout.num_cells + 7);
        } else {
          b.set_action(0, layout.num_actions);
          b.set_next_risk(1, layout.num_risk_states);
        }
        return b.SerializeAsString();
      }
      case Topic::kTables: {
        proto::TableSnapshot s = Snapshot(1);
        if (i % 2 == 0) {
          s.set_num_states(s.num_states() + 1);
        } else {
          s.mutable_main()->RemoveLast();
        }
        return s.SerializeAsString();
      }
      case Topic::kConfig: {
        proto::RunConfig c = config_;
        if (i % 2 == 0) {
          c.set_map_text("R..\n.\n..E\n");  // ragged rows
        } else {
          c.mutable_params()->set_theta_bins(-3);
        }
        return c.SerializeAsString();
      }
      case Topic::kStats: {
        proto::Stats s = Stats();
        if (i % 2 == 0) {
          s.set_actors_alive(5);  // more alive than listed
        } else {
          s.set_success_rate(7);
        }
        return s.SerializeAsString();
      }
      case Topic::kTableDeltas: {
        proto::TableDelta d = Delta(2);
        if (i % 4 == 0) {
          d.mutable_tables(0)->add_values(0);  // values not rows times the row width
        } else if (i % 4 == 1) {
          d.mutable_tables(0)->set_rows(0, layout.NumStates() * layout.NumTables());
        } else if (i % 4 == 2) {
          d.mutable_tables(0)->set_table(7);  // no such table
        } else {
          *d.add_tables() = d.tables(0);  // one table twice
        }
        return d.SerializeAsString();
      }
    }
    return "";
  }

  // Transitions that cannot happen on the run's map, with a record that matches them, in
  // turn: the robot stays on its start and claims every target, the exit and success (issue
  // 11's attack: a learner that believes it learns that staying wins); real steps with one
  // next cell moved elsewhere (a teleport); a real step that collects a target off its cell.
  std::string Impossible(uint64_t i) {
    const GridMap& map = setup_->map();
    const uint32_t all = (uint32_t{1} << map.NumTargets()) - 1;
    std::vector<Transition> ts;
    if (i % 3 == 0 || map.NumTargets() == 0) {
      const int start = map.Index(map.robot_start);
      for (int k = 0; k < 8; ++k) {
        ts.push_back(
            {.cell = start,
             .mask = k == 0 ? 0 : all,
             .action = setup_->params().stay_action ? kStay : kNorth,
             .layer = 0,
             .events = {.collected = map.NumTargets() > 0,
                        .entered_exit = true,
                        .success = true,
                        .entered_target = static_cast<int8_t>(map.NumTargets() > 0 ? 0 : -1)},
             .next_cell = start,
             .next_mask = all});
      }
    } else {
      ts = Transitions(8);
      Transition& t = ts[bytes_() % ts.size()];
      if (i % 3 == 1) {
        t.next_cell = FreeCellAway(t.cell);
      } else {
        t.events.entered_target = 0;
        t.events.collected = true;
        t.next_mask |= 1;
      }
    }
    std::vector<EpisodeSummary> records;
    for (const Transition& t : ts) {
      if (t.events.success) {
        records.push_back({.reward = setup_->params().exit_reward,
                           .steps = 1,
                           .targets = map.NumTargets(),
                           .success = true});
      }
    }
    return EncodeBatch(sender_, incarnation_, 1, ts, records);
  }
  // A made-up actor id and process, two processes an id: ids from kFirstMadeUpId in turn
  // (honest actors have the low ids), each batch a real first step of an episode, so that
  // only the learner's limits on identities stop it (issue 11: 64,000 ids × 2 used to make
  // every snapshot carry 128k acknowledgements, more than actors take).
  // Each made-up id needs a writer of its own (DDS binds a transitions writer to one actor by
  // its partition), so the ids cycle through kMadeUpIds, twice the learner's limit on actors.
  Message Identity(uint64_t i) {
    constexpr uint32_t kFirstMadeUpId = 1000, kMadeUpIds = 512;
    if (!first_step_) first_step_ = Transitions(1)[0];
    const uint32_t id = kFirstMadeUpId + (i / 2) % kMadeUpIds;
    const uint64_t incarnation = incarnation_ + i % 2;
    return {.payload = EncodeBatch(id, incarnation, 1, {*first_step_}, {}), .seq = 1, .sender = id};
  }
  // A free cell at least two steps from `cell`.
  int FreeCellAway(int cell) const {
    const GridMap& map = setup_->map();
    for (int c = 0; c < map.NumCells(); ++c) {
      const Cell a = map.CellAt(c), b = map.CellAt(cell);
      if (!map.obstacle[c] && std::abs(a.x - b.x) + std::abs(a.y - b.y) >= 2) return c;
    }
    return cell;
  }
  // 1000 successful episodes, plausible counts, and no transition behind them: a learner that
  // counts records as they come ends a run early on them and shows their success.
  std::string FakeEpisodes() {
    const EpisodeSummary fake{.reward = setup_->params().exit_reward,
                              .steps = std::min(20, setup_->params().max_steps),
                              .targets = setup_->map().NumTargets(),
                              .success = true};
    return EncodeBatch(sender_, incarnation_, 1, {}, std::vector<EpisodeSummary>(1000, fake));
  }

  std::string Schema() {
    const uint32_t schema = kWireSchema + 1 + bytes_() % 100;
    switch (topic_) {
      case Topic::kTransitions: {
        proto::TransitionBatch b = Batch();
        b.set_schema(schema);
        return b.SerializeAsString();
      }
      case Topic::kTables: {
        proto::TableSnapshot s = Snapshot(1);
        s.set_schema(schema);
        return s.SerializeAsString();
      }
      case Topic::kConfig: {
        proto::RunConfig c = config_;
        c.set_schema_version(schema);
        return c.SerializeAsString();
      }
      case Topic::kStats: {
        proto::Stats s = Stats();
        s.set_schema(schema);
        return s.SerializeAsString();
      }
      case Topic::kTableDeltas: {
        proto::TableDelta d = Delta(2);
        d.set_schema(schema);
        return d.SerializeAsString();
      }
    }
    return "";
  }

  // Sequence numbers replayed, reordered, zero and far ahead, on otherwise valid messages.
  Message Replay(uint64_t i) {
    constexpr uint64_t kBase = 1000;
    const uint64_t round = i / 6, step = i % 6;
    // In each round of six: n+1, n+1 again, n (older), 0, n+2 + kMaxSeqGap, n+2.
    const uint64_t n = kBase + 2 * round;
    const uint64_t seqs[] = {n + 1, n + 1, n, 0, n + 2 + kMaxSeqGap, n + 2};
    const uint64_t seq = seqs[step];
    switch (topic_) {
      case Topic::kTransitions:
        return {.payload = Valid(), .seq = seq};
      case Topic::kTables: {
        // Version 1 again (stale) and versions far beyond what any learner reaches.
        const uint64_t version = step == 4 ? std::numeric_limits<uint64_t>::max() : 1;
        proto::TableSnapshot s = Snapshot(version);
        s.set_done(true);  // taken, it would stop every actor
        return {.payload = s.SerializeAsString(), .seq = seq};
      }
      case Topic::kConfig: {
        // Another run's configuration (another seed), and the run's own again.
        proto::RunConfig c = config_;
        if (step % 2 == 0) c.set_seed(c.seed() + 1 + round);
        return {.payload = c.SerializeAsString(), .seq = seq};
      }
      case Topic::kStats:
        return {.payload = Stats().SerializeAsString(), .seq = seq};
      case Topic::kTableDeltas: {
        // A delta of version 1 (older than any table an actor holds) and one far beyond.
        const uint64_t version = step == 4 ? std::numeric_limits<uint64_t>::max() : 1;
        proto::TableDelta d = Delta(version);
        d.set_done(true);
        return {.payload = d.SerializeAsString(), .seq = seq};
      }
    }
    return {};
  }

  // Issue 11's "one packet silences an honest actor": a valid batch under the actor's real
  // process (its incarnation, read from the snapshot's acknowledgements) with a sequence number
  // as far ahead as the learner takes. A learner that keys the process by the payload alone
  // takes it, and then counts all the actor's real batches as duplicates.
  Message Silence(uint64_t i) {
    for (const ActorAck& ack : snapshot_.acks) {
      if (ack.actor_id != sender_) continue;
      return {.payload = EncodeBatch(sender_, ack.incarnation, 1, Transitions(1), {}),
              .seq = ack.seq + kMaxSeqGap - i};
    }
    return {.payload = Valid()};
  }
  // A real batch padded with an unknown field (protobuf keeps it and parses the rest) to
  // kHugeValidBytes: a receiver that copies what DDS hands it holds it several times over.
  std::string HugeValid() {
    std::string payload = Valid();
    constexpr uint32_t kTag = (1999u << 3) | 2;                 // field 1999, length-delimited
    const uint64_t pad = kHugeValidBytes - payload.size() - 8;  // 8: the tag and the length
    for (uint64_t v : {uint64_t{kTag}, pad}) {
      for (; v >= 0x80; v >>= 7) payload.push_back(static_cast<char>(v | 0x80));
      payload.push_back(static_cast<char>(v));
    }
    payload.append(pad, 'x');
    return payload;
  }
  // A rogue learner's tables: the next epoch (as a resumed learner's), a version of its own,
  // and every other one says "done" (taken, it would stop every actor).
  Message RogueTables(uint64_t i) {
    AgentTables tables(setup_->layout());
    return {.payload = EncodeSnapshot(tables, {.version = 1 + i,
                                               .done = i % 2 == 1,
                                               .published_unix_ns = absl::ToUnixNanos(absl::Now()),
                                               .epoch = snapshot_.epoch + 1})};
  }

  proto::RunConfig config_;
  std::unique_ptr<RunSetup> setup_;
  SnapshotInfo snapshot_;
  Topic topic_;
  uint32_t sender_;
  uint64_t incarnation_;
  std::optional<Transition> first_step_;  // identities: one first step, made once
  std::string config_run_id_;
  std::mt19937_64 bytes_;
};

// The run's configuration as an actor takes it (CheckLearnerEnvelope, DecodeConfig).
absl::StatusOr<proto::RunConfig> WaitForConfig(Transport* transport, const std::string& run_id,
                                               absl::Duration wait, const std::atomic<bool>& stop) {
  absl::StatusOr<std::unique_ptr<Reader>> reader = transport->CreateReader(Topic::kConfig);
  if (!reader.ok()) return reader.status();
  const absl::Time deadline = absl::Now() + wait;
  std::vector<Envelope> got;
  while (absl::Now() < deadline && !stop.load()) {
    (*reader)->Wait(absl::Milliseconds(50));
    got.clear();
    if (absl::StatusOr<int> n = (*reader)->Take(&got, 1 << 16); !n.ok()) return n.status();
    for (const Envelope& e : got) {
      proto::RunConfig config;
      DropReason reason = DropReason::kDecode;
      if (!CheckLearnerEnvelope(e, run_id) && DecodeConfig(e.payload, &config, &reason)) {
        return config;
      }
    }
  }
  return absl::DeadlineExceededError(absl::StrCat(
      "no run configuration within ", absl::FormatDuration(wait), " on ", transport->Describe()));
}

// What to send, from the flags.
struct SendPlan {
  Topic topic;
  int64_t count;  // 0: no limit
  absl::Duration interval;
  uint32_t sender;
};

// Checks the flags (exits 2 on bad input) and makes the plan: flood has no pause and, unless
// --count is given, no limit; the sender is the topic's usual one unless --sender is given.
SendPlan SendPlanFromFlagsOrExit() {
  ValidateRunAddressFlagsOrExit();
  RequireFlag(std::find(std::begin(kKinds), std::end(kKinds), FLAGS_kind) != std::end(kKinds),
              "kind", FLAGS_kind, absl::StrCat("must be one of ", absl::StrJoin(kKinds, " ")));
  const bool participants = FLAGS_kind == "participants";
  if (participants && FLAGS_topic.empty()) FLAGS_topic = "stats";  // none is used
  const auto* topic = std::find_if(std::begin(kTopics), std::end(kTopics),
                                   [](const auto& t) { return FLAGS_topic == t.name; });
  RequireFlag(topic != std::end(kTopics), "topic", FLAGS_topic,
              "must be one of transitions tables config stats");
  RequireFlag(topic->topic == Topic::kTransitions ||
                  std::find(std::begin(kTransitionKinds), std::end(kTransitionKinds), FLAGS_kind) ==
                      std::end(kTransitionKinds),
              "kind", FLAGS_kind, "is a kind of the transitions topic only");
  RequireFlag(topic->topic == Topic::kTables || FLAGS_kind != "rogue_learner", "kind", FLAGS_kind,
              "is a kind of the tables topic only");
  RequireFlag(!participants || (FLAGS_count >= 1 && FLAGS_count <= 1000), "count", FLAGS_count,
              "must be in [1, 1000] for --kind=participants (processes)");
  RequireFlag(FLAGS_seconds > 0 && std::isfinite(FLAGS_seconds), "seconds", FLAGS_seconds,
              "must be > 0");
  RequireFlag(FLAGS_count >= 0, "count", FLAGS_count, "must be >= 0");
  RequireFlag(FLAGS_interval_ms >= 0, "interval_ms", FLAGS_interval_ms, "must be >= 0");
  RequireFlag(FLAGS_sender >= -1 && FLAGS_sender <= int64_t{kLearnerSender}, "sender", FLAGS_sender,
              "must be -1 or in [0, 4294967295]");
  RequireFlag(FLAGS_wait_s > 0, "wait_s", FLAGS_wait_s, "must be > 0");
  const bool flood = FLAGS_kind == "flood";
  const bool count_given = !google::GetCommandLineFlagInfoOrDie("count").is_default;
  return {.topic = topic->topic,
          .count = flood && !count_given ? 0 : FLAGS_count,
          .interval = absl::Milliseconds(flood ? 0 : FLAGS_interval_ms),
          .sender = FLAGS_sender >= 0                     ? static_cast<uint32_t>(FLAGS_sender)
                    : FLAGS_kind == "silence"             ? 0  // the first honest actor
                    : topic->topic == Topic::kTransitions ? kMaxActorId
                                                          : kLearnerSender};
}

// The writers an attack sends with: one for the config, tables or stats topic; on the
// transitions topic one per sender it claims, since DDS binds a transitions writer to one actor
// (its partition): the attacker without DDS Security makes a writer for each id it speaks for.
class Writers {
 public:
  Writers(Transport* transport, Topic topic) : transport_(transport), topic_(topic) {}

  absl::StatusOr<Writer*> For(uint32_t sender, const std::atomic<bool>& stop) {
    const uint32_t key = topic_ == Topic::kTransitions ? sender : kLearnerSender;
    if (auto it = writers_.find(key); it != writers_.end()) return it->second.get();
    absl::StatusOr<std::unique_ptr<Writer>> w = topic_ == Topic::kTransitions
                                                    ? transport_->CreateTransitionsWriter(sender)
                                                    : transport_->CreateWriter(topic_);
    if (!w.ok()) return w.status();
    // A new transitions writer's samples reach only readers already matched: wait for one.
    for (const absl::Time end = absl::Now() + absl::Seconds(1);
         topic_ == Topic::kTransitions && (*w)->MatchedReaders() == 0 && absl::Now() < end &&
         !stop.load();) {
      absl::SleepFor(absl::Milliseconds(2));
    }
    return (writers_[key] = std::move(*w)).get();
  }

 private:
  Transport* transport_;
  Topic topic_;
  std::map<uint32_t, std::unique_ptr<Writer>> writers_;
};

// Sends --kind messages until --seconds, the plan's count or a signal, then says how many;
// the exit code (1: a write failed otherwise than by a full reader's timeout).
int SendAll(const SendPlan& plan, Injector* injector, Writers* writers,
            const std::atomic<bool>& stop) {
  const absl::Time start = absl::Now();
  const absl::Time end = start + absl::Seconds(FLAGS_seconds);
  uint64_t sent = 0, refused = 0, seq = 0;
  while (!stop.load() && absl::Now() < end &&
         (plan.count == 0 || static_cast<int64_t>(sent) < plan.count)) {
    Message m = injector->Make(FLAGS_kind, sent);
    const Envelope e{m.run_id.empty() ? FLAGS_run_id : m.run_id, m.sender.value_or(plan.sender),
                     m.seq != 0 || FLAGS_kind == "replay" ? m.seq : ++seq, std::move(m.payload)};
    // A keep-all reader that is full (transitions) makes the write wait: that is the reader
    // defending itself, so a message it did not take is counted, not retried.
    absl::StatusOr<Writer*> writer = writers->For(e.sender, stop);
    if (!writer.ok()) {
      std::fprintf(stderr, "mndq_inject: DDS refused a writer on %s as sender %u: %s\n",
                   TopicName(plan.topic), e.sender, std::string(writer.status().message()).c_str());
      return 1;
    }
    const absl::Status s = (*writer)->Write(e, absl::Milliseconds(100));
    if (!s.ok() && !absl::IsDeadlineExceeded(s)) {
      std::fprintf(stderr, "mndq_inject: %s\n", std::string(s.message()).c_str());
      return 1;
    }
    ++sent;
    refused += !s.ok();
    if (plan.interval > absl::ZeroDuration()) absl::SleepFor(plan.interval);
  }
  std::printf(
      "mndq_inject: %llu %s messages on %s of run %s as sender %u in %.1f s (%llu not "
      "taken by a reader in time)\n",
      static_cast<unsigned long long>(sent), FLAGS_kind.c_str(), TopicName(plan.topic),
      FLAGS_run_id.c_str(), plan.sender, absl::ToDoubleSeconds(absl::Now() - start),
      static_cast<unsigned long long>(refused));
  // Transient-local samples stay with the writer; give late reliable deliveries a moment.
  absl::SleepFor(absl::Milliseconds(200));
  return 0;
}

// The run's newest snapshot as an actor takes it; for silence, one that acknowledges `actor`.
absl::StatusOr<SnapshotInfo> WaitForSnapshot(Transport* transport, const RunSetup& setup,
                                             std::optional<uint32_t> actor, absl::Duration wait,
                                             const std::atomic<bool>& stop) {
  absl::StatusOr<std::unique_ptr<Reader>> reader = transport->CreateReader(Topic::kTables);
  if (!reader.ok()) return reader.status();
  const absl::Time deadline = absl::Now() + wait;
  std::vector<Envelope> got;
  AgentTables tables(setup.layout());
  while (absl::Now() < deadline && !stop.load()) {
    (*reader)->Wait(absl::Milliseconds(50));
    got.clear();
    if (absl::StatusOr<int> n = (*reader)->Take(&got, 64); !n.ok()) return n.status();
    for (const Envelope& e : got) {
      SnapshotInfo info;
      DropReason reason = DropReason::kDecode;
      if (CheckLearnerEnvelope(e, FLAGS_run_id) ||
          !DecodeSnapshot(e.payload, &tables, &info, &reason)) {
        continue;
      }
      if (!actor || std::any_of(info.acks.begin(), info.acks.end(),
                                [&](const ActorAck& a) { return a.actor_id == *actor; })) {
        return info;
      }
    }
  }
  return absl::DeadlineExceededError(
      absl::StrCat("no table snapshot", actor ? absl::StrCat(" acknowledging actor ", *actor) : "",
                   " within ", absl::FormatDuration(wait), " on ", transport->Describe()));
}

// --kind=participants: --count processes that each join the domain (one DDS participant, so
// one participant index each) and stay until --seconds pass or a signal; they die with this
// process (PR_SET_PDEATHSIG) and are reaped before it exits.
int HoldParticipants(const std::atomic<bool>& stop) {
  std::vector<pid_t> children;
  for (int64_t i = 0; i < FLAGS_count; ++i) {
    const pid_t pid = fork();
    if (pid < 0) break;
    if (pid == 0) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() == 1) _exit(0);
      auto transport = DdsTransport::Create(FLAGS_dds_domain, "mndq-inject-participants");
      if (!transport.ok()) {
        std::fprintf(stderr, "mndq_inject: process %lld: %s\n", static_cast<long long>(i),
                     std::string(transport.status().message()).c_str());
        _exit(1);
      }
      for (const absl::Time end = absl::Now() + absl::Seconds(FLAGS_seconds);
           absl::Now() < end && !stop.load();) {
        absl::SleepFor(absl::Milliseconds(100));
      }
      transport->reset();
      _exit(0);
    }
    children.push_back(pid);
    // One after another, as processes are started by hand or by a script: all at once, 200
    // participants' discovery of each other is more than 2 cores do in a minute.
    absl::SleepFor(absl::Milliseconds(50));
  }
  std::printf("mndq_inject: %zu processes joined DDS domain %d\n", children.size(),
              FLAGS_dds_domain);
  std::fflush(stdout);
  int failed = 0;
  for (pid_t pid : children) {
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      if (stop.load()) kill(pid, SIGTERM);
    }
    failed += !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    if (WIFSIGNALED(status)) {
      std::fprintf(stderr, "mndq_inject: process %d: signal %d\n", pid, WTERMSIG(status));
    }
  }
  if (failed > 0) std::fprintf(stderr, "mndq_inject: %d processes could not join\n", failed);
  return failed > 0 ? 1 : 0;
}

// --kind=passive_reader: a reader on the run's transitions topic, reliable, keep-all, with
// room for one sample, that never takes one, for --seconds (issue 11: it held every actor's
// writes). Made with Cyclone's own calls, since the transport's readers read.
int PassiveReader(const std::atomic<bool>& stop) {
  if (absl::StatusOr<std::string> config = UseProjectDdsConfig(); !config.ok()) {
    std::fprintf(stderr, "mndq_inject: %s\n", std::string(config.status().message()).c_str());
    return 1;
  }
  const dds_entity_t participant = dds_create_participant(FLAGS_dds_domain, nullptr, nullptr);
  if (participant < 0) {
    std::fprintf(stderr, "mndq_inject: dds_create_participant: %s\n", dds_strretcode(-participant));
    return 1;
  }
  dds_qos_t* qos = dds_create_qos();
  dds_qset_partition1(qos, AnyActorPartition(FLAGS_run_id).c_str());  // where actors write
  const dds_entity_t subscriber = dds_create_subscriber(participant, qos, nullptr);
  dds_delete_qos(qos);
  const dds_entity_t topic = dds_create_topic(participant, &mndq_BatchEnvelope_desc,
                                              TopicName(Topic::kTransitions), nullptr, nullptr);
  qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_resource_limits(qos, 1, 1, 1);
  const dds_entity_t reader = subscriber < 0 || topic < 0
                                  ? DDS_RETCODE_ERROR
                                  : dds_create_reader(subscriber, topic, qos, nullptr);
  dds_delete_qos(qos);
  if (reader < 0) {
    std::fprintf(stderr, "mndq_inject: DDS refused a reader on %s: %s\n",
                 TopicName(Topic::kTransitions), dds_strretcode(-reader));
    dds_delete(participant);
    return 1;
  }
  std::printf("mndq_inject: a reader on %s of run %s that never reads, for %g s\n",
              TopicName(Topic::kTransitions), FLAGS_run_id.c_str(), FLAGS_seconds);
  std::fflush(stdout);
  for (const absl::Time end = absl::Now() + absl::Seconds(FLAGS_seconds);
       absl::Now() < end && !stop.load();) {
    absl::SleepFor(absl::Milliseconds(50));
  }
  // Deleting the participant can wait as long as the actors resend what this reader refuses
  // (seen for a minute): give it 2 s, then leave without it (peers see it gone after the lease).
  std::atomic<bool> deleted{false};
  std::thread([participant, &deleted] {
    dds_delete(participant);
    deleted = true;
  }).detach();
  for (int i = 0; i < 40 && !deleted.load(); ++i) absl::SleepFor(absl::Milliseconds(50));
  if (!deleted.load()) {
    std::printf("mndq_inject: DDS did not delete the reader within 2 s; leaving without it\n");
    std::fflush(stdout);
    _exit(0);
  }
  return 0;
}

int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  SetFlagHelp("run_id", "the run to attack (its DDS partition)");
  ParseFlagsOrExit(argc, argv,
                   "publishes hostile messages on a run's DDS topics.\n"
                   "  mndq_inject --run_id=X --topic=transitions|tables|config|stats --kind=K");
  google::InitGoogleLogging(argv[0]);
  const SendPlan plan = SendPlanFromFlagsOrExit();

  const std::atomic<bool>& stop = StopFlag();
  if (FLAGS_kind == "participants") return HoldParticipants(stop);
  if (FLAGS_kind == "passive_reader") return PassiveReader(stop);
  absl::StatusOr<std::unique_ptr<DdsTransport>> transport =
      DdsTransport::Create(FLAGS_dds_domain, FLAGS_run_id);
  if (!transport.ok()) {
    std::fprintf(stderr, "mndq_inject: %s\n", std::string(transport.status().message()).c_str());
    return 1;
  }
  const ShutdownWatchdog watchdog;  // after the transport: it goes first
  // The writer first: a participant that may not publish here hears so before anything else.
  Writers writers(transport->get(), plan.topic);
  if (absl::StatusOr<Writer*> writer = writers.For(plan.sender, stop); !writer.ok()) {
    std::fprintf(stderr, "mndq_inject: DDS refused a writer on %s as sender %u: %s\n",
                 TopicName(plan.topic), plan.sender,
                 std::string(writer.status().message()).c_str());
    return 1;
  }
  absl::StatusOr<proto::RunConfig> config =
      WaitForConfig(transport->get(), FLAGS_run_id, absl::Seconds(FLAGS_wait_s), stop);
  if (!config.ok()) {
    if (stop.load()) return 0;
    std::fprintf(stderr, "mndq_inject: %s\n", std::string(config.status().message()).c_str());
    return 1;
  }
  absl::StatusOr<std::unique_ptr<RunSetup>> setup = RunSetup::FromConfig(*config);
  CHECK(setup.ok()) << "DecodeConfig accepted it: " << setup.status();
  Injector injector(*config, std::move(*setup), plan.topic, plan.sender);
  injector.set_run_id(FLAGS_run_id);
  std::unique_ptr<Writer> config_writer;  // rogue_learner: it poses as the run's learner
  if (FLAGS_kind == "silence" || FLAGS_kind == "rogue_learner") {
    absl::StatusOr<SnapshotInfo> info = WaitForSnapshot(
        transport->get(), injector.setup(),
        FLAGS_kind == "silence" ? std::optional<uint32_t>(plan.sender) : std::nullopt,
        absl::Seconds(FLAGS_wait_s), stop);
    if (!info.ok()) {
      if (stop.load()) return 0;
      std::fprintf(stderr, "mndq_inject: %s\n", std::string(info.status().message()).c_str());
      return 1;
    }
    injector.set_snapshot(*info);
  }
  if (FLAGS_kind == "rogue_learner") {
    absl::StatusOr<std::unique_ptr<Writer>> w = (*transport)->CreateWriter(Topic::kConfig);
    if (!w.ok() || !(*w)->Write({FLAGS_run_id, kLearnerSender, 1, config->SerializeAsString()},
                                absl::Seconds(1))
                        .ok()) {
      std::fprintf(stderr, "mndq_inject: DDS refused the run's configuration\n");
      return 1;
    }
    config_writer = std::move(*w);
  }
  return SendAll(plan, &injector, &writers, stop);
}

}  // namespace
}  // namespace mndq

int main(int argc, char** argv) { return mndq::Main(argc, argv); }
