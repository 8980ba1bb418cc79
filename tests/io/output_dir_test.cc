// Output folders: complete or absent, never at the cost of files sgcal did
// not make, never over an input, and what killed runs left is cleaned up.
#include "io/output_dir.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "scenes/errors.h"

namespace sgcal {
namespace {

namespace fs = std::filesystem;

class OutputDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sgcal_output_dir_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::string Read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  static void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  int Entries() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  fs::path dir_;
};

TEST_F(OutputDirTest, ANewFolderAppearsOnlyOnCommit) {
  {
    StagedOutputDir out((dir_ / "out").string(), {"--out", "run", false, {}});
    Write(out.path() / "a.txt", "1");
    EXPECT_FALSE(fs::exists(dir_ / "out"));
    out.Commit();
  }
  EXPECT_EQ(Read(dir_ / "out" / "a.txt"), "1");
  EXPECT_TRUE(fs::exists(dir_ / "out" / kOutputMarker));
  {  // no Commit (an error): nothing changes, no staging left
    StagedOutputDir out((dir_ / "out").string(), {"--out", "run", false, {}});
    Write(out.path() / "a.txt", "2");
  }
  EXPECT_EQ(Read(dir_ / "out" / "a.txt"), "1");
  EXPECT_EQ(Entries(), 1);
}

TEST_F(OutputDirTest, AnEarlierOutputOfTheSameCommandIsReplacedAnythingElseIsRefused) {
  {
    StagedOutputDir out((dir_ / "out").string(), {"--out", "run", false, {}});
    Write(out.path() / "old.txt", "old");
    out.Commit();
  }
  {
    StagedOutputDir out((dir_ / "out").string(), {"--out", "run", false, {}});
    Write(out.path() / "new.txt", "new");
    out.Commit();
  }
  EXPECT_FALSE(fs::exists(dir_ / "out" / "old.txt"));
  EXPECT_EQ(Read(dir_ / "out" / "new.txt"), "new");
  // Another command's output, and a user's folder, are refused and untouched.
  EXPECT_THROW(StagedOutputDir((dir_ / "out").string(), {"--out", "simulate", false, {}}), InputError);
  fs::create_directories(dir_ / "mine");
  Write(dir_ / "mine" / "thesis.tex", "precious");
  try {
    StagedOutputDir out((dir_ / "mine").string(), {"--out", "run", false, {}});
    ADD_FAILURE() << "a user's folder was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Read(dir_ / "mine" / "thesis.tex"), "precious");
  // An empty folder is fine.
  fs::create_directories(dir_ / "empty");
  StagedOutputDir ok((dir_ / "empty").string(), {"--out", "run", false, {}});
  ok.Commit();
  EXPECT_TRUE(fs::exists(dir_ / "empty" / kOutputMarker));
}

TEST_F(OutputDirTest, ForceWritesBesideTheUsersFilesAndDeletesNone) {
  fs::create_directories(dir_ / "mine");
  Write(dir_ / "mine" / "thesis.tex", "precious");
  Write(dir_ / "mine" / "report.json", "stale");
  StagedOutputDir out((dir_ / "mine").string(), {"--out", "run", true, {}});
  Write(out.path() / "report.json", "fresh");
  out.Commit();
  EXPECT_EQ(Read(dir_ / "mine" / "thesis.tex"), "precious");
  EXPECT_EQ(Read(dir_ / "mine" / "report.json"), "fresh");
  EXPECT_EQ(Entries(), 1);  // no staging folder left
}

TEST_F(OutputDirTest, AnOutputThatIsOrContainsAnInputIsRefused) {
  fs::create_directories(dir_ / "d");
  Write(dir_ / "d" / "s.yaml", "scene");
  EXPECT_THROW(StagedOutputDir((dir_ / "d").string(), {"--out", "run", true, {(dir_ / "d" / "s.yaml").string()}}),
               InputError);
  EXPECT_THROW(StagedOutputDir(dir_.string(), {"--out", "run", true, {(dir_ / "d" / "s.yaml").string()}}), InputError);
  // The same file by another name.
  EXPECT_THROW(PrepareOutputFile((dir_ / "d" / ".." / "d" / "s.yaml").string(), "--out", {(dir_ / "d" / "s.yaml").string()}),
               InputError);
  fs::create_symlink(dir_ / "d" / "s.yaml", dir_ / "link.yaml");
  EXPECT_THROW(PrepareOutputFile((dir_ / "link.yaml").string(), "--out", {(dir_ / "d" / "s.yaml").string()}), InputError);
  EXPECT_EQ(Read(dir_ / "d" / "s.yaml"), "scene");
  // A folder where the file should be, a missing folder, "." as an output folder.
  EXPECT_THROW(PrepareOutputFile((dir_ / "d").string(), "--out", {}), InputError);
  EXPECT_THROW(PrepareOutputFile((dir_ / "nowhere" / "x.json").string(), "--out", {}), InputError);
  EXPECT_THROW(StagedOutputDir((dir_ / "nowhere" / "out").string(), {"--out", "run", false, {}}), InputError);
  EXPECT_NO_THROW(PrepareOutputFile((dir_ / "d" / "obs.json").string(), "--out", {(dir_ / "d" / "s.yaml").string()}));
}

TEST_F(OutputDirTest, WhatAKilledRunLeftIsRemovedAndNothingElse) {
  // A staging folder and a temporary file of a process that no longer exists (PID 2^22 + 1 is
  // beyond Linux's pid_max default of 2^22), one of a live process (this one), and a user's look-alike.
  const long dead = (1L << 22) + 1;
  const fs::path stale = dir_ / (".out.sgcal-staging-" + std::to_string(dead) + "-0");
  fs::create_directories(stale);
  Write(stale / kOutputMarker, "{\"format\": \"sgcal-output\", \"version\": 1, \"command\": \"run\"}");
  const fs::path live = dir_ / (".out.sgcal-staging-" + std::to_string(::getpid()) + "-99");
  fs::create_directories(live);
  Write(live / kOutputMarker, "{\"format\": \"sgcal-output\", \"version\": 1, \"command\": \"run\"}");
  const fs::path lookalike = dir_ / (".out.sgcal-staging-" + std::to_string(dead) + "-1");
  fs::create_directories(lookalike);
  Write(lookalike / "notes.txt", "not sgcal's");
  {
    StagedOutputDir out((dir_ / "out").string(), {"--out", "run", false, {}});
    out.Commit();
  }
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(lookalike / "notes.txt"));
  // Temporary files beside an output file.
  Write(dir_ / (".obs.tmp-" + std::to_string(dead) + ".json"), "half");
  Write(dir_ / (".obs.tmp-" + std::to_string(::getpid()) + ".json"), "in use");
  Write(dir_ / ".obs.tmp-notes.json", "a user's");
  PrepareOutputFile((dir_ / "obs.json").string(), "--out", {});
  EXPECT_FALSE(fs::exists(dir_ / (".obs.tmp-" + std::to_string(dead) + ".json")));
  EXPECT_TRUE(fs::exists(dir_ / (".obs.tmp-" + std::to_string(::getpid()) + ".json")));
  EXPECT_TRUE(fs::exists(dir_ / ".obs.tmp-notes.json"));
}

}  // namespace
}  // namespace sgcal
