#include "pipeline/output_dir.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <system_error>

#include <fmt/format.h>

#include "pipeline/log.h"
#include "scenes/errors.h"

#ifndef SGCAL_SOURCE_DIR
#define SGCAL_SOURCE_DIR "."
#endif

namespace sgcal {

namespace fs = std::filesystem;

StagedOutputDir::StagedOutputDir(const std::string& out_dir, const std::string& option) : option_(option) {
  if (out_dir.empty()) throw InputError(option + ": expected a folder, got an empty path");
  out_ = fs::absolute(fs::path(out_dir)).lexically_normal();
  if (out_.filename().empty()) out_ = out_.parent_path();
  std::error_code ec;
  if (fs::exists(out_, ec) && !fs::is_directory(out_, ec))
    throw InputError(fmt::format("{} {}: expected a folder, got an existing file", option, out_dir));
  const fs::path parent = out_.parent_path();
  fs::create_directories(parent, ec);
  staging_ = parent / fmt::format(".{}.sgcal-staging-{}", out_.filename().string(), getpid());
  fs::remove_all(staging_, ec);
  if (!fs::create_directories(staging_, ec) || ec)
    throw InputError(fmt::format("{} {}: cannot write in {} ({})", option, out_dir, parent.string(),
                                 ec ? ec.message() : "permission denied"));
}

StagedOutputDir::~StagedOutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedOutputDir::Commit() {
  std::error_code ec;
  const fs::path old = out_.parent_path() / fmt::format(".{}.sgcal-old-{}", out_.filename().string(), getpid());
  if (fs::exists(out_, ec)) {
    fs::rename(out_, old, ec);
    if (ec) throw RunError(fmt::format("{} {}: cannot replace the old folder ({})", option_, out_.string(), ec.message()));
  }
  fs::rename(staging_, out_, ec);
  if (ec) throw RunError(fmt::format("{} {}: cannot move the results into place ({})", option_, out_.string(), ec.message()));
  committed_ = true;
  fs::remove_all(old, ec);
}

bool RunPlotScript(const std::string& script, const std::vector<std::string>& args) {
  const fs::path path = fs::path(SGCAL_SOURCE_DIR) / "scripts" / script;
  const std::string python = "/usr/bin/python3";
  if (!fs::exists(path) || !fs::exists(python)) {
    LogInfo("plot {} skipped: needs {} and {}", script, python, path.string());
    return false;
  }
  // An argument vector, no shell: nothing from input is ever parsed as a command.
  std::vector<std::string> argv_s = {python, path.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);  // its output is a log: stderr
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  if (spawned != 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    LogInfo("plot {} could not be made (is python3-matplotlib installed?)", script);
    return false;
  }
  return true;
}

}  // namespace sgcal
