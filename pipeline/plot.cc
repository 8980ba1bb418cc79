#include "pipeline/plot.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "pipeline/log.h"

#ifndef SGCAL_SOURCE_DIR
#define SGCAL_SOURCE_DIR "."
#endif

namespace sgcal {

namespace fs = std::filesystem;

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
