#include "pipeline/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>

#include "pipeline/log.h"

#ifndef SGCAL_SOURCE_DIR
#define SGCAL_SOURCE_DIR "."
#endif

namespace sgcal {
namespace {

namespace fs = std::filesystem;

const char kPython[] = "/usr/bin/python3";

// Spawns Python on the script (an argument vector, no shell: nothing from
// input is ever parsed as a command); stdin_fd >= 0 becomes its stdin. -1
// (and a log line) when Python or the script is missing or spawn fails.
pid_t SpawnPlotScript(const std::string& script, const std::vector<std::string>& args, int stdin_fd) {
  const fs::path path = fs::path(SGCAL_SOURCE_DIR) / "scripts" / script;
  if (!fs::exists(path) || !fs::exists(kPython)) {
    LogInfo("plot {} skipped: needs {} and {}", script, kPython, path.string());
    return -1;
  }
  std::vector<std::string> argv_s = {kPython, path.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, STDERR_FILENO, STDOUT_FILENO);  // its output is a log: stderr
  if (stdin_fd >= 0) posix_spawn_file_actions_adddup2(&actions, stdin_fd, STDIN_FILENO);
  pid_t pid = -1;
  const int spawned = posix_spawn(&pid, kPython, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    LogInfo("plot {} could not be made (is python3-matplotlib installed?)", script);
    return -1;
  }
  return pid;
}

bool WaitForPlot(const std::string& script, pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    LogInfo("plot {} could not be made (is python3-matplotlib installed?)", script);
    return false;
  }
  return true;
}

}  // namespace

bool RunPlotScript(const std::string& script, const std::vector<std::string>& args) {
  const pid_t pid = SpawnPlotScript(script, args, -1);
  return pid > 0 && WaitForPlot(script, pid);
}

PendingPlot::PendingPlot(const std::string& script, const std::vector<std::string>& args)
    : script_(script), args_(args) {
  // A socket rather than a pipe: send() with MSG_NOSIGNAL cannot raise SIGPIPE
  // when the script has already died (matplotlib missing, say).
  int fds[2];
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) {
    run_at_go_ = true;  // made when its input is ready, as RunPlotScript does
    return;
  }
  std::vector<std::string> when_told = {"--when-told"};
  when_told.insert(when_told.end(), args.begin(), args.end());
  pid_ = SpawnPlotScript(script, when_told, fds[1]);  // dup2 onto stdin clears close-on-exec there only
  close(fds[1]);
  if (pid_ > 0) socket_ = fds[0];
  else close(fds[0]);
}

PendingPlot::~PendingPlot() {
  if (pid_ <= 0) return;
  close(socket_);  // end of input: the script exits without writing
  int status = 0;
  waitpid(pid_, &status, 0);
}

bool PendingPlot::Go() {
  if (run_at_go_) return RunPlotScript(script_, args_);
  if (pid_ <= 0) return false;
  const char go[] = "go\n";
  const bool told = send(socket_, go, sizeof(go) - 1, MSG_NOSIGNAL) == static_cast<ssize_t>(sizeof(go) - 1);
  close(socket_);
  const pid_t pid = pid_;
  pid_ = -1;
  return WaitForPlot(script_, pid) && told;
}

}  // namespace sgcal
