// What the binaries share on the command line (common/cli/cli.h, run_address_flags.h): exit
// code 1 with "<program>: <what>: <message>" on a failure, exit code 2 naming the flag on bad
// input, and --help with each binary's own text for a shared flag. Death tests: each exits.
#include "common/cli/cli.h"

#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "common/cli/run_address_flags.h"
#include "common/transport/run_address.h"
#include "common/util/files.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

using ::testing::ExitedWithCode;

// Before ParseFlagsOrExit names the program, messages start with "mndq".
TEST(ExitOnErrorTest, DoesNothingOnOk) { ExitOnError(absl::OkStatus(), "what"); }

TEST(ExitOnErrorDeathTest, PrintsWhatAndTheMessageAndExits1) {
  EXPECT_EXIT(ExitOnError(absl::InternalError("disk full"), "episodes.csv"), ExitedWithCode(1),
              "^mndq: episodes.csv: disk full\n$");
  EXPECT_EXIT(ExitOnError(absl::InternalError("disk full")), ExitedWithCode(1),
              "^mndq: disk full\n$");
}

TEST(CreateFolderOrExitDeathTest, NamesTheFlagAndExits2) {
  const std::string file = testing::TempDir() + "cli_test_file_" + std::to_string(getpid());
  ASSERT_TRUE(WriteTextFile(file, "a file, not a folder").ok());
  EXPECT_EXIT(CreateFolderOrExit("out", file + "/run"), ExitedWithCode(kExitBadInput),
              "^mndq: --out=" + file + "/run: cannot create folder: ");
  std::filesystem::remove(file);
}

TEST(RunAddressFlagsDeathTest, ABadRunIdOrDomainExits2NamingTheFlag) {
  FLAGS_run_id = "a/b";
  EXPECT_EXIT(ValidateRunAddressFlagsOrExit(), ExitedWithCode(kExitBadInput),
              "^mndq: --run_id=a/b: ");
  FLAGS_run_id = "r1";
  FLAGS_dds_domain = kMaxDdsDomain + 1;
  EXPECT_EXIT(ValidateRunAddressFlagsOrExit(), ExitedWithCode(kExitBadInput),
              "^mndq: --dds_domain=231: ");
  EXPECT_EXIT(ValidateDdsDomainFlagOrExit(), ExitedWithCode(kExitBadInput),
              "^mndq: --dds_domain=231: ");
  FLAGS_dds_domain = 0;
  ValidateRunAddressFlagsOrExit();
}

// --help prints to stdout; the death test reads stderr, so the child sends the one to the other.
void PrintHelpToStderr() {
  dup2(2, 1);
  char program[] = "cli_test";
  char help[] = "--help";
  char* argv[] = {program, help, nullptr};
  ParseFlagsOrExit(2, argv, "tests the flags");
}

TEST(SetFlagHelpDeathTest, HelpShowsTheBinarysTextForASharedFlag) {
  SetFlagHelp("run_id", "the run this test watches");
  EXPECT_EXIT(PrintHelpToStderr(), ExitedWithCode(0),
              "--run_id \\(string, default \"\"\\)\n      the run this test watches\n");
}

// --flagfile=FILE: its lines set flags as the command line does, in order (a later flag wins),
// and a bad line stops with the file and line named and exit 2 (gflags itself ignored a bad
// value in a flagfile and exited 1 on a missing file).
void Parse(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ParseFlagsOrExit(static_cast<int>(args.size()), argv.data(), "tests the flags");
}

TEST(FlagfileTest, SetsItsFlagsInOrder) {
  const std::string file = testing::TempDir() + "cli_test_flags_" + std::to_string(getpid());
  ASSERT_TRUE(
      WriteTextFile(file, "# a run's flags\n\n--run_id=from_file\n  --dds_domain=7  \n").ok());
  Parse({"cli_test", "--flagfile=" + file});
  EXPECT_EQ(FLAGS_run_id, "from_file");
  EXPECT_EQ(FLAGS_dds_domain, 7);
  Parse({"cli_test", "--flagfile", file, "--dds_domain=9"});
  EXPECT_EQ(FLAGS_dds_domain, 9);
  FLAGS_run_id = "r1";
  FLAGS_dds_domain = 0;
  std::filesystem::remove(file);
}

TEST(FlagfileDeathTest, ABadLineOrFileExits2NamingIt) {
  const std::string file = testing::TempDir() + "cli_test_bad_flags_" + std::to_string(getpid());
  ASSERT_TRUE(WriteTextFile(file, "--run_id=ok\n--dds_domain=abc\n").ok());
  EXPECT_EXIT(Parse({"cli_test", "--flagfile=" + file}), ExitedWithCode(kExitBadInput),
              "cli_test: " + file + ":2: --dds_domain=abc: not a valid int32");
  ASSERT_TRUE(WriteTextFile(file, "--no_such_flag=1\n").ok());
  EXPECT_EXIT(Parse({"cli_test", "--flagfile=" + file}), ExitedWithCode(kExitBadInput),
              file + ":1: unknown flag --no_such_flag");
  ASSERT_TRUE(WriteTextFile(file, "run_id=x\n").ok());
  EXPECT_EXIT(Parse({"cli_test", "--flagfile=" + file}), ExitedWithCode(kExitBadInput),
              file + ":1: 'run_id=x' is not a flag");
  EXPECT_EXIT(Parse({"cli_test", "--flagfile=" + file + ".missing"}), ExitedWithCode(kExitBadInput),
              "--flagfile=" + file + ".missing: ");
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace mndq
