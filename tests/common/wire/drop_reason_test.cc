// The drop reasons' names: one each, distinct, a round trip through DropReasonFromName, short
// enough for a report on the wire, and the same list as proto/README.md's Validation table.
#include "common/wire/drop_reason.h"

#include <set>
#include <sstream>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_split.h"
#include "common/util/files.h"
#include "common/wire/wire.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

TEST(DropReasonTest, EveryValueIsListedOnceInOrder) {
  int i = 0;
  for (DropReason reason : kAllDropReasons) EXPECT_EQ(static_cast<int>(reason), i++);
}

TEST(DropReasonTest, NamesAreDistinctNonEmptyAndRoundTrip) {
  std::set<std::string> names;
  for (DropReason reason : kAllDropReasons) {
    const std::string name(DropReasonName(reason));
    EXPECT_FALSE(name.empty()) << static_cast<int>(reason);
    EXPECT_LE(name.size(), kMaxReasonLength) << name;  // fits an actor's report
    EXPECT_TRUE(names.insert(name).second) << name << " twice";
    EXPECT_EQ(DropReasonFromName(name), reason) << name;
    EXPECT_EQ(DropReasonName(*DropReasonFromName(name)), name);
    std::ostringstream printed;
    printed << reason;
    EXPECT_EQ(printed.str(), name);
  }
}

TEST(DropReasonTest, TheWireNamesAreTheOnesReceiversAlwaysCounted) {
  // Part of the wire format (stats, actors' reports): a rename would split a count in two.
  EXPECT_EQ(DropReasonName(DropReason::kDecode), "decode");
  EXPECT_EQ(DropReasonName(DropReason::kSchema), "schema");
  EXPECT_EQ(DropReasonName(DropReason::kRunId), "run_id");
  EXPECT_EQ(DropReasonName(DropReason::kSender), "sender");
  EXPECT_EQ(DropReasonName(DropReason::kDims), "dims");
  EXPECT_EQ(DropReasonName(DropReason::kRange), "range");
  EXPECT_EQ(DropReasonName(DropReason::kNonFinite), "nonfinite");
  EXPECT_EQ(DropReasonName(DropReason::kDuplicate), "duplicate");
  EXPECT_EQ(DropReasonName(DropReason::kStale), "stale");
  EXPECT_EQ(DropReasonName(DropReason::kSequence), "sequence");
  EXPECT_EQ(DropReasonName(DropReason::kConflict), "conflict");
  EXPECT_EQ(DropReasonName(DropReason::kIdentities), "identities");
  EXPECT_EQ(DropReasonName(DropReason::kImpossible), "impossible");
  EXPECT_EQ(DropReasonName(DropReason::kEpisode), "episode");
  EXPECT_EQ(DropReasonName(DropReason::kImpostor), "impostor");
  EXPECT_EQ(DropReasonName(DropReason::kForeign), "foreign");
  EXPECT_EQ(DropReasonName(DropReason::kQuarantined), "quarantined");
  EXPECT_EQ(std::size(kAllDropReasons), 17u);
}

TEST(DropReasonTest, OtherNamesAreNoReason) {
  // "other" sums what actors report under names that are none of these.
  for (const char* name : {"", "Decode", "decode ", "lost", "nan", "x", "other"}) {
    EXPECT_EQ(DropReasonFromName(name), std::nullopt) << name;
  }
}

// proto/README.md, "Validation": one table row "| `name` | what failed |" per reason.
TEST(DropReasonTest, TheWireFormatPageListsEveryReason) {
  absl::StatusOr<std::string> page = ReadFile(MNDQ_SOURCE_DIR "/proto/README.md");
  ASSERT_TRUE(page.ok()) << page.status();
  const size_t start = page->find("## Validation");
  ASSERT_NE(start, std::string::npos);
  const size_t end = page->find("\n## ", start + 1);
  std::set<std::string> listed;
  for (absl::string_view line : absl::StrSplit(page->substr(start, end - start), '\n')) {
    if (!absl::StartsWith(line, "| `")) continue;
    const size_t close = line.find('`', 3);
    ASSERT_NE(close, absl::string_view::npos) << line;
    listed.insert(std::string(line.substr(3, close - 3)));
  }
  std::set<std::string> names;
  for (DropReason reason : kAllDropReasons) names.insert(std::string(DropReasonName(reason)));
  EXPECT_EQ(listed, names);
}

}  // namespace
}  // namespace mndq
