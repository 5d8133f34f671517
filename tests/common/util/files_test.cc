#include "common/util/files.h"

#include <filesystem>

#include "common/util/data_files.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace mndq {
namespace {

using ::testing::HasSubstr;

std::string TempPath(const std::string& name) {
  return (std::filesystem::path(testing::TempDir()) / name).string();
}

TEST(FilesTest, WriteThenReadGivesTheBytesBack) {
  const std::string path = TempPath("files_test_roundtrip");
  const std::string bytes("a\0b\nc", 5);
  ASSERT_TRUE(WriteTextFile(path, bytes).ok());
  EXPECT_EQ(*ReadFile(path), bytes);
  ASSERT_TRUE(WriteFileAtomically(path, "new").ok());
  EXPECT_EQ(*ReadFile(path), "new");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(FilesTest, ErrorsNameThePath) {
  const absl::StatusOr<std::string> missing = ReadFile(TempPath("no_such_file"));
  EXPECT_THAT(missing.status().message(), HasSubstr("no_such_file: cannot open file"));
  EXPECT_THAT(ReadFile(testing::TempDir()).status().message(), HasSubstr("is a folder"));
  EXPECT_THAT(WriteFileAtomically(TempPath("no_such_dir/x"), "x").message(),
              HasSubstr("no_such_dir/x.tmp"));
}

TEST(FilesTest, Fnv1a64MatchesTheReferenceVectors) {
  // Test vectors of the FNV reference (Noll): "" and "a".
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(HashHex("a"), "af63dc4c8601ec8c");
}

TEST(DataFilesTest, TheBuildTreeHasTheInstalledLayout) {
  // Test binaries live in build/bin like the programs, so they see build/share/mndq.
  EXPECT_TRUE(FindDataFile("cyclonedds.xml").ok());
  EXPECT_TRUE(FindDataFile("plot.py").ok());
  EXPECT_TRUE(FindDataFile("maps/scene2_20x20.txt").ok());
  EXPECT_THAT(FindDataFile("nothing.txt").status().message(), HasSubstr("nothing.txt not found"));
}

TEST(DataFilesTest, AMapNotFoundAsGivenIsLookedUpAmongTheBundledOnes) {
  const std::string bundled = ResolveMapPath("no/such/folder/scene2_10x10.txt");
  EXPECT_EQ(bundled, FindDataFile("maps/scene2_10x10.txt")->string());
  EXPECT_EQ(ResolveMapPath("no_such_map.txt"), "no_such_map.txt");  // its error names it
  const std::string here = TempPath("scene2_10x10.txt");
  ASSERT_TRUE(WriteTextFile(here, "x").ok());
  EXPECT_EQ(ResolveMapPath(here), here);  // a file that exists is taken as given
}

}  // namespace
}  // namespace mndq
