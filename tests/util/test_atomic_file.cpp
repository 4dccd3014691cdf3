// Files written by name appear whole or not at all (util/atomic_file.hpp): experiment tables,
// figures, logs and hypothesis spaces.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "contactfuse/core/errors.hpp"
#include "util/atomic_file.hpp"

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
  const fs::path d = fs::temp_directory_path() / ("cf_atomic_" + name);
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

}  // namespace
}  // namespace contactfuse
