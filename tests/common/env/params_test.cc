// One definition per parameter (common/env/params.h): every entry of the lists is a field of
// proto::Params, a flag with the same default and help, survives the proto round trip, is
// range-checked, and has a row in the flag tables of docs/; and nothing exists in one of those
// places without an entry.
#include "common/env/params.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "common/cli/run_flags.h"
#include "common/run/proto_convert.h"
#include "gflags/gflags.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "proto/mndq.pb.h"

namespace mndq {
namespace {

using google::protobuf::Descriptor;
using google::protobuf::FieldDescriptor;

// "int32" → TYPE_INT32 and so on.
FieldDescriptor::Type ProtoType(const std::string& type) {
  if (type == "double") return FieldDescriptor::TYPE_DOUBLE;
  if (type == "int32") return FieldDescriptor::TYPE_INT32;
  EXPECT_EQ(type, "bool");
  return FieldDescriptor::TYPE_BOOL;
}

// The table's entries by flag name.
std::map<std::string, ParamInfo> ByFlag() {
  std::map<std::string, ParamInfo> out;
  for (const ParamInfo& p : ParamTable()) EXPECT_TRUE(out.emplace(p.flag, p).second) << p.flag;
  return out;
}

// "1e-3", "true", "`100000`" → the number (true is 1).
bool ParseDefault(std::string text, double* value) {
  text.erase(std::remove(text.begin(), text.end(), '`'), text.end());
  text.erase(0, text.find_first_not_of(' '));
  text.erase(text.find_last_not_of(' ') + 1);
  if (text == "true" || text == "false") {
    *value = text == "true";
    return true;
  }
  return absl::SimpleAtod(text, value);
}

TEST(ParamsTest, TheProtoHasAFieldForEveryEntryAndNoOther) {
  const std::map<std::string, ParamInfo> table = ByFlag();
  std::set<std::string> seen;
  const auto check = [&](const Descriptor* d, const std::string& prefix) {
    for (int i = 0; i < d->field_count(); ++i) {
      const FieldDescriptor* f = d->field(i);
      // ddpg: the DDPG list; patrolman: a word, not in the lists (its own test below).
      if (prefix.empty() && (f->name() == "ddpg" || f->name() == "patrolman")) continue;
      const std::string flag = prefix + f->name();
      auto it = table.find(flag);
      ASSERT_NE(it, table.end()) << d->full_name() << "." << f->name()
                                 << " has no entry in common/env/params.h";
      EXPECT_EQ(f->type(), ProtoType(it->second.type)) << flag;
      seen.insert(flag);
    }
  };
  check(proto::Params::descriptor(), "");
  check(proto::DdpgParams::descriptor(), "ddpg_");
  for (const auto& [flag, info] : table)
    EXPECT_TRUE(seen.count(flag)) << flag << ": no proto field";
}

TEST(ParamsTest, EveryEntryIsAFlagWithItsDefaultAndHelp) {
  for (const ParamInfo& p : ParamTable()) {
    gflags::CommandLineFlagInfo info;
    ASSERT_TRUE(gflags::GetCommandLineFlagInfo(p.flag.c_str(), &info)) << "--" << p.flag;
    EXPECT_EQ(info.type, p.type) << p.flag;
    EXPECT_EQ(info.description, p.help) << p.flag;
    double value = 0;
    ASSERT_TRUE(ParseDefault(info.default_value, &value)) << p.flag << ": " << info.default_value;
    EXPECT_EQ(value, p.default_value) << p.flag;
  }
}

TEST(ParamsTest, DefaultsOfTheStructAreTheTableDefaults) {
  const proto::Params q = ToProto(Params{});
  const auto check = [](const google::protobuf::Message& m, const std::string& prefix,
                        const std::map<std::string, ParamInfo>& table) {
    const google::protobuf::Reflection* r = m.GetReflection();
    const Descriptor* d = m.GetDescriptor();
    for (int i = 0; i < d->field_count(); ++i) {
      const FieldDescriptor* f = d->field(i);
      if (f->type() == FieldDescriptor::TYPE_MESSAGE || f->name() == "patrolman") continue;
      const double def = table.at(prefix + f->name()).default_value;
      switch (f->type()) {
        case FieldDescriptor::TYPE_DOUBLE:
          EXPECT_EQ(r->GetDouble(m, f), def) << f->name();
          break;
        case FieldDescriptor::TYPE_INT32:
          EXPECT_EQ(r->GetInt32(m, f), def) << f->name();
          break;
        default:
          EXPECT_EQ(r->GetBool(m, f), def != 0) << f->name();
          break;
      }
    }
  };
  check(q, "", ByFlag());
  check(q.ddpg(), "ddpg_", ByFlag());
}

// Every flag set to a value that is not its default reaches proto::Params and comes back.
TEST(ParamsTest, EveryFlagReachesTheProtoAndComesBack) {
  gflags::FlagSaver restore;
  std::map<std::string, std::string> set;
  int k = 0;
  for (const ParamInfo& p : ParamTable()) {
    ++k;
    std::string value = p.type == "bool"    ? (p.default_value != 0 ? "false" : "true")
                        : p.type == "int32" ? absl::StrCat(static_cast<int>(p.default_value) + k)
                                            : absl::StrCat(p.default_value + 0.001 * k);
    ASSERT_FALSE(gflags::SetCommandLineOption(p.flag.c_str(), value.c_str()).empty()) << p.flag;
    set[p.flag] = value;
  }
  const Params params = ParamsFromFlags();
  const proto::Params q = ToProto(params);
  EXPECT_EQ(ToProto(FromProto(q)).SerializeAsString(), q.SerializeAsString());
  const auto check = [&](const google::protobuf::Message& m, const std::string& prefix) {
    const google::protobuf::Reflection* r = m.GetReflection();
    const Descriptor* d = m.GetDescriptor();
    for (int i = 0; i < d->field_count(); ++i) {
      const FieldDescriptor* f = d->field(i);
      if (f->type() == FieldDescriptor::TYPE_MESSAGE || f->name() == "patrolman") continue;
      const std::string& want = set.at(prefix + f->name());
      double w = 0;
      ASSERT_TRUE(ParseDefault(want, &w));
      switch (f->type()) {
        case FieldDescriptor::TYPE_DOUBLE:
          EXPECT_DOUBLE_EQ(r->GetDouble(m, f), w) << f->name();
          break;
        case FieldDescriptor::TYPE_INT32:
          EXPECT_EQ(r->GetInt32(m, f), w) << f->name();
          break;
        default:
          EXPECT_EQ(r->GetBool(m, f), w != 0) << f->name();
          break;
      }
    }
  };
  check(q, "");
  check(q.ddpg(), "ddpg_");
}

// A value no range admits (NaN, INT_MIN) is refused with a message naming the flag.
TEST(ParamsTest, EveryNumericParameterIsRangeChecked) {
  for (const ParamInfo& p : ParamTable()) {
    if (p.type == "bool") continue;
    gflags::FlagSaver restore;
    const std::string bad = p.type == "double" ? "nan" : "-2147483648";
    ASSERT_FALSE(gflags::SetCommandLineOption(p.flag.c_str(), bad.c_str()).empty()) << p.flag;
    const absl::Status s = ValidateParams(ParamsFromFlags());
    EXPECT_FALSE(s.ok()) << "--" << p.flag << "=" << bad << " was accepted";
    EXPECT_THAT(std::string(s.message()), testing::StartsWith(absl::StrCat("--", p.flag, "=")))
        << s;
  }
  EXPECT_TRUE(ValidateParams(Params{}).ok());
}

// Rows "| `--flag` | default | meaning |" in README.md and docs/*.md.
std::map<std::string, std::string> DocumentedFlags() {
  std::map<std::string, std::string> rows;
  const std::regex row(R"(^\| `--([a-z0-9_]+)` \| ([^|]*) \|)");
  std::vector<std::filesystem::path> pages = {MNDQ_SOURCE_DIR "/README.md"};
  for (const auto& e : std::filesystem::directory_iterator(MNDQ_SOURCE_DIR "/docs")) {
    if (e.path().extension() == ".md") pages.push_back(e.path());
  }
  for (const auto& page : pages) {
    std::ifstream in(page);
    std::string line;
    while (std::getline(in, line)) {
      std::smatch m;
      if (std::regex_search(line, m, row)) rows.emplace(m[1], m[2]);
    }
  }
  return rows;
}

TEST(ParamsTest, EveryParameterHasARowInTheDocsWithItsDefault) {
  const std::map<std::string, std::string> rows = DocumentedFlags();
  for (const ParamInfo& p : ParamTable()) {
    auto it = rows.find(p.flag);
    ASSERT_NE(it, rows.end()) << "--" << p.flag << " has no row | `--" << p.flag
                              << "` | default | meaning | in README.md or docs/*.md";
    double documented = 0;
    ASSERT_TRUE(ParseDefault(it->second, &documented)) << p.flag << ": " << it->second;
    EXPECT_EQ(documented, p.default_value) << "--" << p.flag << ": the docs say " << it->second;
  }
}

// --patrolman: a word that reaches proto::Params and comes back; configurations written before
// it existed (no field) ran the scripted patrolman and read as such.
TEST(ParamsTest, PatrolmanFlagReachesTheProtoAndOldConfigsAreScripted) {
  gflags::FlagSaver restore;
  EXPECT_EQ(Params{}.patrolman, PatrolMode::kLearned);
  EXPECT_EQ(ToProto(Params{}).patrolman(), "learned");
  ASSERT_FALSE(gflags::SetCommandLineOption("patrolman", "scripted").empty());
  const proto::Params q = ToProto(ParamsFromFlags());
  EXPECT_EQ(q.patrolman(), "scripted");
  EXPECT_EQ(FromProto(q).patrolman, PatrolMode::kScripted);
  proto::Params old = q;
  old.clear_patrolman();
  EXPECT_EQ(FromProto(old).patrolman, PatrolMode::kScripted);
  PatrolMode mode = PatrolMode::kLearned;
  const absl::Status bad = ParsePatrolMode("smart", &mode);
  EXPECT_EQ(bad.message(), "--patrolman=smart: must be learned or scripted");
  const std::map<std::string, std::string> rows = DocumentedFlags();
  ASSERT_TRUE(rows.count("patrolman")) << "--patrolman has no row in the docs";
  EXPECT_NE(rows.at("patrolman").find("learned"), std::string::npos);
}

}  // namespace
}  // namespace mndq
