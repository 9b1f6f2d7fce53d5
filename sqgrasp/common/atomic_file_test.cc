#include "sqgrasp/common/atomic_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "sqgrasp/testing/read_file.h"
#include "sqgrasp/testing/scratch_dir.h"

namespace sqgrasp {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

class AtomicFileTest : public test::ScratchDirTest {
 protected:
  // Files in the scratch directory other than the named ones (temporaries).
  int StrayFiles(const std::vector<std::string>& expected) const {
    int stray = 0;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir_)) {
      const std::string name = entry.path().filename().string();
      if (std::find(expected.begin(), expected.end(), name) == expected.end()) ++stray;
    }
    return stray;
  }
};

TEST_F(AtomicFileTest, WritesAndReplacesWholeFiles) {
  const std::string path = PathOf("out.json");
  WriteFileAtomically("test", path, "first");
  EXPECT_EQ(test::ReadFile(path), "first");
  WriteFileAtomically("test", path, "second, longer");
  EXPECT_EQ(test::ReadFile(path), "second, longer");
  EXPECT_EQ(StrayFiles({"out.json"}), 0);
}

TEST_F(AtomicFileTest, RefusesAMissingDirectoryAndLeavesNothing) {
  EXPECT_THAT([&] { WriteFileAtomically("sqgrasp", PathOf("missing/out.json"), "x"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("sqgrasp: output directory")));
  EXPECT_EQ(StrayFiles({}), 0);
}

TEST_F(AtomicFileTest, RefusesADeviceInsteadOfReplacingIt) {
  EXPECT_THAT([] { WriteFileAtomically("sqgrasp", "/dev/null", "x"); },
              ThrowsMessage<std::invalid_argument>(HasSubstr("not a regular file")));
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST_F(AtomicFileTest, SeveralFilesAppearTogetherOrNotAtAll) {
  const std::string a = PathOf("a.json"), b = PathOf("b.html");
  WriteFilesAtomically("test", {{a, "A"}, {b, "B"}});
  EXPECT_EQ(test::ReadFile(a), "A");
  EXPECT_EQ(test::ReadFile(b), "B");
  // The second target cannot be written: neither is replaced.
  EXPECT_THROW(WriteFilesAtomically("test", {{a, "new A"}, {PathOf("no/dir.html"), "x"}}),
               std::invalid_argument);
  EXPECT_EQ(test::ReadFile(a), "A");
  EXPECT_EQ(StrayFiles({"a.json", "b.html"}), 0);
}

}  // namespace
}  // namespace sqgrasp
