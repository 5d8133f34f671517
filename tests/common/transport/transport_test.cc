// One contract, two transports (typed tests): what common/transport/transport.h promises holds for
// the in-process transport and for Cyclone DDS on loopback.
#include <atomic>
#include <memory>
#include <thread>

#include "absl/strings/str_cat.h"
#include "common/transport/dds_transport.h"
#include "common/transport/inproc_transport.h"
#include "common/transport/run_address.h"
#include "dds/dds.h"
#include "envelope.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

// A run id no other test (or test process) uses, so parallel tests do not meet.
std::string UniqueRunId(const std::string& name) {
  return absl::StrCat("test-", name, "-", getpid(), "-", absl::ToUnixNanos(absl::Now()));
}

class InprocFactory {
 public:
  std::unique_ptr<Transport> Make(const std::string& run_id) {
    return std::make_unique<InprocTransport>(&bus_, run_id);
  }
  // In-process delivery is immediate.
  static constexpr absl::Duration kDiscovery = absl::ZeroDuration();
  // Envelopes a transitions reader holds before writers block.
  static constexpr int kTransitionsDepth = 8;

 private:
  InprocBus bus_{8};
};

class DdsFactory {
 public:
  std::unique_ptr<Transport> Make(const std::string& run_id) {
    auto t = DdsTransport::Create(0, run_id);
    EXPECT_TRUE(t.ok()) << t.status();
    return t.ok() ? std::move(*t) : nullptr;
  }
  // Time for readers and writers to discover each other.
  static constexpr absl::Duration kDiscovery = absl::Milliseconds(500);
  static constexpr int kTransitionsDepth = kDdsTransitionsDepth;
};

template <typename Factory>
class TransportContractTest : public testing::Test {
 protected:
  Factory factory_;
};

using Factories = testing::Types<InprocFactory, DdsFactory>;
TYPED_TEST_SUITE(TransportContractTest, Factories);

Envelope Make(const std::string& run_id, uint64_t seq, const std::string& payload) {
  return Envelope{run_id, 7, seq, payload};
}

// Takes until `n` envelopes arrived or `timeout` passed.
std::vector<Envelope> TakeN(Reader& reader, size_t n, absl::Duration timeout) {
  std::vector<Envelope> got;
  const absl::Time deadline = absl::Now() + timeout;
  while (got.size() < n && absl::Now() < deadline) {
    reader.Wait(absl::Milliseconds(20));
    EXPECT_TRUE(reader.Take(&got, 1000).ok());
  }
  return got;
}

TYPED_TEST(TransportContractTest, TransitionsArriveInOrderAndComplete) {
  const std::string run = UniqueRunId("order");
  auto a = this->factory_.Make(run), b = this->factory_.Make(run);
  auto reader = b->CreateReader(Topic::kTransitions);
  auto writer = a->CreateTransitionsWriter(7);
  ASSERT_TRUE(reader.ok() && writer.ok());
  absl::SleepFor(TypeParam::kDiscovery);
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (uint64_t i = 1; i <= 200; ++i) {
      ASSERT_TRUE(
          (*writer)->Write(Make(run, i, std::string(1000, char(i))), absl::Seconds(10)).ok());
    }
    done = true;
  });
  const std::vector<Envelope> got = TakeN(**reader, 200, absl::Seconds(10));
  producer.join();
  ASSERT_EQ(got.size(), 200u);
  for (uint64_t i = 0; i < 200; ++i) {
    EXPECT_EQ(got[i].seq, i + 1);
    EXPECT_EQ(got[i].run_id, run);
    EXPECT_EQ(got[i].sender, 7u);
    EXPECT_EQ(got[i].payload, std::string(1000, char(i + 1)));
  }
}

TYPED_TEST(TransportContractTest, ASlowReaderBlocksTheWriterInsteadOfLosingData) {
  const std::string run = UniqueRunId("backpressure");
  auto a = this->factory_.Make(run), b = this->factory_.Make(run);
  auto reader = b->CreateReader(Topic::kTransitions);
  auto writer = a->CreateTransitionsWriter(7);
  ASSERT_TRUE(reader.ok() && writer.ok());
  absl::SleepFor(TypeParam::kDiscovery);
  constexpr int kCount = TypeParam::kTransitionsDepth + 400;
  std::thread producer([&] {
    for (uint64_t i = 1; i <= kCount; ++i) {
      ASSERT_TRUE((*writer)->Write(Make(run, i, std::string(1000, 'x')), absl::Seconds(30)).ok());
    }
  });
  absl::SleepFor(absl::Milliseconds(300));  // the reader takes nothing for a while
  const std::vector<Envelope> got = TakeN(**reader, kCount, absl::Seconds(30));
  producer.join();
  ASSERT_EQ(got.size(), static_cast<size_t>(kCount));
  for (int i = 0; i < kCount; ++i) EXPECT_EQ(got[i].seq, static_cast<uint64_t>(i + 1));
  EXPECT_GT((*writer)->blocked_writes(), 0u);
}

TYPED_TEST(TransportContractTest, ASaturatedReaderServesEverySender) {
  const std::string run = UniqueRunId("fair");
  auto reader_side = this->factory_.Make(run);
  auto reader = reader_side->CreateReader(Topic::kTransitions);
  ASSERT_TRUE(reader.ok());
  constexpr int kSenders = 3;
  std::vector<std::unique_ptr<Transport>> sides;
  std::vector<std::unique_ptr<Writer>> writers;
  for (int i = 0; i < kSenders; ++i) {
    sides.push_back(this->factory_.Make(run));
    writers.push_back(std::move(*sides.back()->CreateTransitionsWriter(i)));
  }
  absl::SleepFor(TypeParam::kDiscovery);
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (int i = 0; i < kSenders; ++i) {
    threads.emplace_back([&, i] {
      for (uint64_t seq = 1; !stop; ++seq) {
        Envelope e{run, static_cast<uint32_t>(i), seq, std::string(2000, 'x')};
        while (!stop && !writers[i]->Write(e, absl::Milliseconds(50)).ok()) {
        }
      }
    });
  }
  // The reader is the bottleneck, as a busy learner is: it takes everything there is (a
  // keyed DDS take returns one sender's samples after another's, so a partial take would
  // favour the first) and then spends 200 µs on each envelope.
  std::vector<int> got(kSenders, 0);
  const absl::Time end = absl::Now() + absl::Seconds(2);
  while (absl::Now() < end) {
    std::vector<Envelope> batch;
    (*reader)->Wait(absl::Milliseconds(10));
    ASSERT_TRUE((*reader)->Take(&batch, 100000).ok());
    for (const Envelope& e : batch) ++got[e.sender];
    absl::SleepFor(absl::Microseconds(200) * static_cast<double>(batch.size()));
  }
  stop = true;
  for (std::thread& t : threads) t.join();
  const int total = got[0] + got[1] + got[2];
  ASSERT_GT(total, 100);
  for (int i = 0; i < kSenders; ++i) {
    EXPECT_GT(got[i], total / (2 * kSenders))
        << "sender " << i << " starved: " << got[i] << " of " << total;
  }
}

TYPED_TEST(TransportContractTest, ALateReaderGetsTheNewestTableOnly) {
  const std::string run = UniqueRunId("late");
  auto a = this->factory_.Make(run);
  auto writer = a->CreateWriter(Topic::kTables);
  ASSERT_TRUE(writer.ok());
  for (uint64_t v = 1; v <= 5; ++v) {
    ASSERT_TRUE((*writer)->Write(Make(run, v, absl::StrCat("table ", v)), absl::Seconds(1)).ok());
  }
  auto b = this->factory_.Make(run);
  auto reader = b->CreateReader(Topic::kTables);
  ASSERT_TRUE(reader.ok());
  const absl::Time start = absl::Now();
  const std::vector<Envelope> got = TakeN(**reader, 1, absl::Seconds(1));
  ASSERT_EQ(got.size(), 1u) << "no table within 1 s";
  EXPECT_LT(absl::Now() - start, absl::Seconds(1));
  EXPECT_EQ(got[0].payload, "table 5");
  EXPECT_TRUE(TakeN(**reader, 1, absl::Milliseconds(200)).empty());
}

TYPED_TEST(TransportContractTest, RunsDoNotSeeEachOther) {
  const std::string run = UniqueRunId("mine"), other = UniqueRunId("theirs");
  auto mine = this->factory_.Make(run), theirs = this->factory_.Make(other);
  auto reader = mine->CreateReader(Topic::kStats);
  auto writer = theirs->CreateWriter(Topic::kStats);
  ASSERT_TRUE(reader.ok() && writer.ok());
  absl::SleepFor(TypeParam::kDiscovery);
  ASSERT_TRUE((*writer)->Write(Make(other, 1, "stats"), absl::Seconds(1)).ok());
  EXPECT_TRUE(TakeN(**reader, 1, absl::Milliseconds(300)).empty());
}

// Envelope::origin names the sending process whatever the payload says: one origin per
// transport on every topic, distinct ones for distinct transports, live while a writer is.
TYPED_TEST(TransportContractTest, OriginNamesTheProcessAndLivesWithItsWriters) {
  const std::string run = UniqueRunId("origin");
  auto receiver = this->factory_.Make(run);
  auto config_reader = receiver->CreateReader(Topic::kConfig);
  auto tables_reader = receiver->CreateReader(Topic::kTables);
  ASSERT_TRUE(config_reader.ok() && tables_reader.ok());
  auto a = this->factory_.Make(run), b = this->factory_.Make(run);
  auto a_config = a->CreateWriter(Topic::kConfig), a_tables = a->CreateWriter(Topic::kTables);
  auto b_config = b->CreateWriter(Topic::kConfig);
  ASSERT_TRUE(a_config.ok() && a_tables.ok() && b_config.ok());
  absl::SleepFor(TypeParam::kDiscovery);
  // The same sender id from both: only the origin tells them apart.
  ASSERT_TRUE((*a_config)->Write(Make(run, 1, "a"), absl::Seconds(1)).ok());
  ASSERT_TRUE((*a_tables)->Write(Make(run, 1, "a table"), absl::Seconds(1)).ok());
  ASSERT_TRUE((*b_config)->Write(Envelope{run, 8, 1, "b"}, absl::Seconds(1)).ok());
  const std::vector<Envelope> configs = TakeN(**config_reader, 2, absl::Seconds(2));
  const std::vector<Envelope> tables = TakeN(**tables_reader, 1, absl::Seconds(2));
  ASSERT_EQ(configs.size(), 2u);
  ASSERT_EQ(tables.size(), 1u);
  const Envelope& from_a = configs[0].payload == "a" ? configs[0] : configs[1];
  const Envelope& from_b = configs[0].payload == "a" ? configs[1] : configs[0];
  EXPECT_NE(from_a.origin, 0u);
  EXPECT_NE(from_b.origin, 0u);
  EXPECT_NE(from_a.origin, from_b.origin);
  EXPECT_EQ(tables[0].origin, from_a.origin);  // one process, every topic
  EXPECT_EQ(a->origin(), from_a.origin);
  EXPECT_EQ(b->origin(), from_b.origin);
  EXPECT_TRUE((*config_reader)->OriginAlive(from_a.origin));
  EXPECT_TRUE((*config_reader)->OriginAlive(from_b.origin));
  EXPECT_FALSE((*config_reader)->OriginAlive(0));
  // b goes: its origin is no longer alive; a's is.
  b_config->reset();
  b.reset();
  bool b_gone = false;
  for (const absl::Time deadline = absl::Now() + absl::Seconds(5); absl::Now() < deadline;) {
    if ((b_gone = !(*config_reader)->OriginAlive(from_b.origin))) break;
    absl::SleepFor(absl::Milliseconds(20));
  }
  EXPECT_TRUE(b_gone);
  EXPECT_TRUE((*config_reader)->OriginAlive(from_a.origin));
  EXPECT_TRUE((*tables_reader)->OriginAlive(from_a.origin));
}

// A transitions writer is one actor's: its envelopes arrive bound to that actor whatever their
// sender field says (DDS: by the writer's partition), and only a transitions writer has one.
TYPED_TEST(TransportContractTest, TransitionsArriveBoundToTheWritersActor) {
  const std::string run = UniqueRunId("bound");
  auto receiver = this->factory_.Make(run), sender = this->factory_.Make(run);
  auto reader = receiver->CreateReader(Topic::kTransitions);
  auto config_reader = receiver->CreateReader(Topic::kConfig);
  auto as_3 = sender->CreateTransitionsWriter(3), as_9 = sender->CreateTransitionsWriter(9);
  auto config = sender->CreateWriter(Topic::kConfig);
  ASSERT_TRUE(reader.ok() && config_reader.ok() && as_3.ok() && as_9.ok() && config.ok());
  EXPECT_TRUE(absl::IsInvalidArgument(sender->CreateWriter(Topic::kTransitions).status()));
  absl::SleepFor(TypeParam::kDiscovery);
  ASSERT_TRUE((*as_3)->Write(Envelope{run, 3, 1, "3"}, absl::Seconds(1)).ok());
  ASSERT_TRUE((*as_9)->Write(Envelope{run, 3, 2, "9 claims 3"}, absl::Seconds(1)).ok());
  ASSERT_TRUE((*config)->Write(Envelope{run, 3, 1, "config"}, absl::Seconds(1)).ok());
  std::vector<Envelope> got = TakeN(**reader, 2, absl::Seconds(2));
  ASSERT_EQ(got.size(), 2u);
  if (got[0].payload != "3") std::swap(got[0], got[1]);
  EXPECT_EQ(got[0].bound_sender, std::optional<uint32_t>(3));
  EXPECT_EQ(got[1].sender, 3u);
  EXPECT_EQ(got[1].bound_sender, std::optional<uint32_t>(9));
  const std::vector<Envelope> configs = TakeN(**config_reader, 1, absl::Seconds(2));
  ASSERT_EQ(configs.size(), 1u);
  EXPECT_EQ(configs[0].bound_sender, std::nullopt);
}

TYPED_TEST(TransportContractTest, WaitTimesOutWhenNothingComes) {
  auto t = this->factory_.Make(UniqueRunId("wait"));
  auto reader = t->CreateReader(Topic::kConfig);
  ASSERT_TRUE(reader.ok());
  const absl::Time start = absl::Now();
  EXPECT_FALSE((*reader)->Wait(absl::Milliseconds(100)));
  EXPECT_GE(absl::Now() - start, absl::Milliseconds(90));
}

TEST(DdsConfigTest, UsesTheProjectConfigurationUnlessTheUserSetsOne) {
  unsetenv("CYCLONEDDS_URI");
  absl::StatusOr<std::string> uri = UseProjectDdsConfig();
  ASSERT_TRUE(uri.ok()) << uri.status();
  EXPECT_EQ(*uri, absl::StrCat("file://", MNDQ_SOURCE_DIR, "/deploy/cyclonedds.xml"));
  setenv("CYCLONEDDS_URI", "file:///somewhere/else.xml", 1);
  EXPECT_EQ(*UseProjectDdsConfig(), "file:///somewhere/else.xml");
  unsetenv("CYCLONEDDS_URI");
}

// A hand-made Cyclone writer whose partitions name several actors, or an actor in another form
// than ActorPartition's, speaks for no actor: its envelopes arrive bound to kLearnerSender.
TEST(DdsTransportTest, AWriterOfSeveralOrMalformedActorPartitionsIsBoundToNone) {
  const std::string run = UniqueRunId("partitions");
  auto receiver = DdsTransport::Create(0, run);
  ASSERT_TRUE(receiver.ok()) << receiver.status();
  auto reader = (*receiver)->CreateReader(Topic::kTransitions);
  ASSERT_TRUE(reader.ok());
  const dds_entity_t participant = dds_create_participant(0, nullptr, nullptr);
  ASSERT_GT(participant, 0);
  const dds_entity_t topic =
      dds_create_topic(participant, &mndq_BatchEnvelope_desc, "mndq_transitions", nullptr, nullptr);
  ASSERT_GT(topic, 0);
  const std::string one = ActorPartition(run, 1), two = ActorPartition(run, 2);
  const std::string zero_padded = run + ".actor-01";
  const std::vector<std::vector<const char*>> partitions = {{one.c_str(), two.c_str()},
                                                            {zero_padded.c_str()}};
  std::vector<dds_entity_t> writers;
  for (const auto& names : partitions) {
    dds_qos_t* qos = dds_create_qos();
    dds_qset_partition(qos, static_cast<uint32_t>(names.size()),
                       const_cast<const char**>(names.data()));
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    const dds_entity_t publisher = dds_create_publisher(participant, qos, nullptr);
    writers.push_back(dds_create_writer(publisher, topic, qos, nullptr));
    dds_delete_qos(qos);
    ASSERT_GT(writers.back(), 0);
  }
  absl::SleepFor(absl::Milliseconds(500));
  for (size_t i = 0; i < writers.size(); ++i) {
    mndq_BatchEnvelope m{};
    m.run_id = const_cast<char*>(run.c_str());
    m.sender = 1;
    m.seq = i + 1;
    ASSERT_EQ(dds_write(writers[i], &m), DDS_RETCODE_OK);
  }
  const std::vector<Envelope> got = TakeN(**reader, writers.size(), absl::Seconds(2));
  ASSERT_EQ(got.size(), writers.size());
  for (const Envelope& e : got) EXPECT_EQ(e.bound_sender, std::optional(kLearnerSender)) << e.seq;
  dds_delete(participant);
}

}  // namespace
}  // namespace mndq
