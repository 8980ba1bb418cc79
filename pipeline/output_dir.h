// Output folders that appear complete or not at all: everything is written
// into a hidden staging folder beside OUT, which replaces OUT on Commit().
// Without Commit() (an error, an exception) the staging folder is removed and
// OUT is left as it was.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sgcal {

class StagedOutputDir {
 public:
  // `option` names the CLI option for messages ("--out"). InputError when the
  // folder cannot be created.
  StagedOutputDir(const std::string& out_dir, const std::string& option = "--out");
  ~StagedOutputDir();
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;

  const std::filesystem::path& path() const { return staging_; }  // write here
  std::string file(const std::string& name) const { return (staging_ / name).string(); }
  const std::filesystem::path& final_path() const { return out_; }
  void Commit();  // RunError when the swap fails

 private:
  std::filesystem::path out_, staging_;
  std::string option_;
  bool committed_ = false;
};

// Runs scripts/<script> with /usr/bin/python3 and the arguments as an
// argument vector (posix_spawn, no shell; its output goes to stderr); false
// (and a log line) when Python or matplotlib is missing or it fails.
bool RunPlotScript(const std::string& script, const std::vector<std::string>& args);

}  // namespace sgcal
