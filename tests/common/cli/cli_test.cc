// What the binaries share on the command line (common/cli/cli.h, run_address_flags.h): exit
// code 1 with "<program>: <what>: <message>" on a failure, exit code 2 naming the flag on bad
// input, and --help with each binary's own text for a shared flag. Death tests: each exits.
#include "common/cli/cli.h"

#include <unistd.h>

#include <filesystem>
#include <string>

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

}  // namespace
}  // namespace mndq
