// Files appear whole or not at all (util/whole_file.hpp, and util/atomic_file.hpp that throws): -o
// outputs, batch frames and summaries, experiment tables, figures, logs and hypothesis spaces.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "contactfuse/core/errors.hpp"
#include "util/atomic_file.hpp"
#include "util/whole_file.hpp"

namespace contactfuse {
namespace {

namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("cf_atomic_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(AtomicFile, AnUncommittedFileLeavesNothingAndKeepsTheOldOne) {
  const fs::path dir = fresh_dir("uncommitted");
  const fs::path path = dir / "table.csv";
  std::ofstream(path) << "old";
  {
    AtomicFile<OutputError> f(path.string(), "table");
    f.stream() << "half a ta";
    EXPECT_EQ(read(path), "old") << "the old file stays while the new one is written";
  }  // a run that fails (or throws) here
  EXPECT_EQ(read(path), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1) << "no partial file is left";
  fs::remove_all(dir);
}

TEST(AtomicFile, ACommittedFileReplacesTheOldOneWhole) {
  const fs::path dir = fresh_dir("committed");
  const fs::path path = dir / "table.csv";
  std::ofstream(path) << "old";
  write_file_atomically<OutputError>(path.string(), "new table\n", "table");
  EXPECT_EQ(read(path), "new table\n");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  // A library that writes by name writes the partial file.
  AtomicFile<OutputError> f((dir / "space.ot").string(), "OctoMap file");
  std::ofstream(f.partial()) << "tree";
  EXPECT_FALSE(fs::exists(dir / "space.ot"));
  f.commit();
  EXPECT_EQ(read(dir / "space.ot"), "tree");
  fs::remove_all(dir);
}

TEST(AtomicFile, AFolderThatCannotBeWrittenIsAnOutputErrorNamingTheFile) {
  try {
    write_file_atomically<OutputError>("/nonexistent_folder_cf/table.csv", "x", "table");
    FAIL() << "written into a folder that does not exist";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write table '/nonexistent_folder_cf/table.csv'"), std::string::npos)
        << e.what();
  }
}

TEST(WholeFile, ASymlinkPlantedAtThePartialNameIsNotFollowed) {
  const fs::path dir = fresh_dir("planted");
  const fs::path path = dir / "frames.jsonl", victim = dir / "victim";
  std::ofstream(victim) << "keep";
  fs::create_symlink(victim, path.string() + ".partial-" + std::to_string(::getpid()));
  WholeFile f;
  ASSERT_FALSE(f.open(path.string()).has_value());
  EXPECT_NE(f.partial(), path.string() + ".partial-" + std::to_string(::getpid())) << "a fresh name is taken";
  f.stream() << "frames";
  EXPECT_FALSE(f.commit().has_value());
  EXPECT_EQ(read(path), "frames");
  EXPECT_EQ(read(victim), "keep") << "the planted link's target is untouched";
  fs::remove_all(dir);
}

TEST(WholeFile, ThroughASymlinkTheTargetIsReplacedAndTheLinkStays) {
  const fs::path dir = fresh_dir("symlink");
  const fs::path target = dir / "real.jsonl", link = dir / "link.jsonl";
  std::ofstream(target) << "old";
  fs::create_symlink(target, link);
  {
    WholeFile f;
    ASSERT_FALSE(f.open(link.string()).has_value());
    EXPECT_EQ(f.path(), fs::canonical(target).string());
    f.stream() << "new";
    EXPECT_EQ(read(target), "old");
    EXPECT_FALSE(f.commit().has_value());
  }
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read(link), "new");
  fs::remove_all(dir);
}

TEST(WholeFile, ADeviceIsWrittenInPlaceAndAMissingFolderIsNamed) {
  WholeFile device;
  ASSERT_FALSE(device.open("/dev/null").has_value());
  EXPECT_EQ(device.partial(), "/dev/null");
  device.stream() << "gone";
  EXPECT_FALSE(device.commit().has_value());
  WholeFile missing;
  const auto why = missing.open("/nonexistent_folder_cf/frames.jsonl");
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("/nonexistent_folder_cf/frames.jsonl"), std::string::npos) << *why;
  EXPECT_FALSE(missing.is_open());
}

}  // namespace
}  // namespace contactfuse
