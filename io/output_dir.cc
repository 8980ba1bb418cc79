#include "io/output_dir.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <system_error>

#include <fmt/format.h>

#include "io/json_file.h"
#include "scenes/errors.h"

namespace sgcal {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_staging_counter{0};

fs::path Normal(const fs::path& p) {
  std::error_code ec;
  const fs::path w = fs::weakly_canonical(fs::absolute(p), ec);  // resolves symlinks of the existing part
  return (ec ? fs::absolute(p) : w).lexically_normal();
}

bool ProcessAlive(long pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

// The PID in ".NAME.sgcal-staging-PID-N" / ".NAME.sgcal-old-PID-N", or -1.
long PidAfter(const std::string& name, const std::string& prefix) {
  if (name.rfind(prefix, 0) != 0) return -1;
  const std::string rest = name.substr(prefix.size());
  size_t used = 0;
  try {
    const long pid = std::stol(rest, &used);
    return used > 0 && (used == rest.size() || rest[used] == '-') ? pid : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

std::string MarkerText(const std::string& command) {
  return fmt::format("{{\"format\": \"sgcal-output\", \"version\": 1, \"command\": \"{}\"}}\n", command);
}

// The command recorded in DIR's marker, or "" when it has none.
std::string MarkerCommand(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(dir / kOutputMarker, ec)) return "";
  try {
    const nlohmann::json j = ReadJsonFile((dir / kOutputMarker).string(), "sgcal-output");
    return j.value("command", "");
  } catch (const InputError&) {
    return "";
  }
}

// Staging and half-replaced folders of OUT left by runs that were killed.
void RemoveStale(const fs::path& out) {
  std::error_code ec;
  const std::string name = out.filename().string();
  for (const auto& e : fs::directory_iterator(out.parent_path(), ec)) {
    const std::string n = e.path().filename().string();
    long pid = PidAfter(n, "." + name + ".sgcal-staging-");
    if (pid < 0) pid = PidAfter(n, "." + name + ".sgcal-old-");
    if (pid < 0 || ProcessAlive(pid) || MarkerCommand(e.path()).empty()) continue;  // not ours, or still in use
    fs::remove_all(e.path(), ec);
  }
}

}  // namespace

bool PathContains(const fs::path& a, const fs::path& b) {
  const fs::path na = Normal(a), nb = Normal(b);
  auto ia = na.begin(), ib = nb.begin();
  for (; ia != na.end(); ++ia, ++ib) {
    if (ia->empty()) continue;  // a trailing separator
    if (ib == nb.end() || *ia != *ib) return false;
  }
  return true;
}

StagedOutputDir::StagedOutputDir(const std::string& out_dir, const OutputOptions& options) : options_(options) {
  const std::string& opt = options_.option;
  if (out_dir.empty()) throw InputError(opt + ": expected a folder, got an empty path");
  out_ = Normal(fs::path(out_dir));
  if (out_.filename().empty() || out_.filename() == "." || out_.filename() == "..")
    throw InputError(fmt::format("{} {}: expected a folder to write, got {}", opt, out_dir, out_.string()));
  std::error_code ec;
  const fs::path parent = out_.parent_path();
  if (!fs::is_directory(parent, ec))
    throw InputError(fmt::format("{} {}: the parent folder {} does not exist", opt, out_dir, parent.string()));
  for (const std::string& in : options_.inputs)
    if (!in.empty() && PathContains(out_, in))
      throw InputError(fmt::format("{} {}: would replace the input {}; choose another folder", opt, out_dir, in));
  if (PathContains(out_, fs::current_path(ec)))
    throw InputError(fmt::format("{} {}: is the current folder or contains it; choose a folder to write into", opt, out_dir));
  if (fs::exists(out_, ec)) {
    if (!fs::is_directory(out_, ec))
      throw InputError(fmt::format("{} {}: exists and is not a folder", opt, out_dir));
    const bool empty = fs::is_empty(out_, ec);
    const std::string command = MarkerCommand(out_);
    if (!empty && command != options_.command && !options_.force)
      throw InputError(fmt::format(
          "{} {}: a non-empty folder that is not an earlier `sgcal {}` output ({}); refusing to replace it (choose "
          "another folder, or --force to write into it beside its files)",
          opt, out_dir, options_.command,
          command.empty() ? std::string("no ") + kOutputMarker + " marker" : "it is a `sgcal " + command + "` output"));
  }
  RemoveStale(out_);
  staging_ = parent / fmt::format(".{}.sgcal-staging-{}-{}", out_.filename().string(), getpid(), g_staging_counter++);
  fs::remove_all(staging_, ec);
  if (!fs::create_directories(staging_, ec) || ec)
    throw InputError(fmt::format("{} {}: cannot write in {} ({})", opt, out_dir, parent.string(),
                                 ec ? ec.message() : "permission denied"));
  WriteTextFileAtomic((staging_ / kOutputMarker).string(), MarkerText(options_.command));
}

StagedOutputDir::~StagedOutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void StagedOutputDir::Commit() {
  std::error_code ec;
  const std::string& opt = options_.option;
  const bool merge = fs::exists(out_, ec) && !fs::is_empty(out_, ec) && MarkerCommand(out_) != options_.command;
  if (merge) {  // --force into a folder that is not ours: our entries beside its files
    for (const auto& e : fs::directory_iterator(staging_, ec)) {
      const fs::path to = out_ / e.path().filename();
      if (fs::exists(to, ec)) fs::remove_all(to, ec);
      fs::rename(e.path(), to, ec);
      if (ec) throw RunError(fmt::format("{} {}: cannot move {} into place ({})", opt, out_.string(),
                                         e.path().filename().string(), ec.message()));
    }
    fs::remove_all(staging_, ec);
    committed_ = true;
    return;
  }
  const fs::path old = out_.parent_path() / fmt::format(".{}.sgcal-old-{}-{}", out_.filename().string(), getpid(),
                                                        g_staging_counter++);
  if (fs::exists(out_, ec)) {
    fs::rename(out_, old, ec);
    if (ec) throw RunError(fmt::format("{} {}: cannot replace the old folder ({})", opt, out_.string(), ec.message()));
  }
  fs::rename(staging_, out_, ec);
  if (ec) throw RunError(fmt::format("{} {}: cannot move the results into place ({})", opt, out_.string(), ec.message()));
  committed_ = true;
  fs::remove_all(old, ec);  // an empty folder, or an earlier output of this command
}

void PrepareOutputFile(const std::string& path, const std::string& option, const std::vector<std::string>& inputs) {
  if (path.empty()) throw InputError(option + ": expected a file, got an empty path");
  const fs::path p = Normal(fs::path(path));
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw InputError(fmt::format("{} {}: is a folder; expected a file name", option, path));
  if (!fs::is_directory(p.parent_path(), ec))
    throw InputError(fmt::format("{} {}: the folder {} does not exist", option, path, p.parent_path().string()));
  for (const std::string& in : inputs)
    if (!in.empty() && PathContains(p, in))
      throw InputError(fmt::format("{} {}: is the input {}; choose another file", option, path, in));
  // Temporary files of killed runs: ".STEM.tmp-PID.EXT" (io/atomic_file.h).
  const std::string prefix = "." + p.stem().string() + ".tmp-";
  for (const auto& e : fs::directory_iterator(p.parent_path(), ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() < p.extension().string().size() ||
        n.compare(n.size() - p.extension().string().size(), std::string::npos, p.extension().string()) != 0)
      continue;
    const long pid = PidAfter(n.substr(0, n.size() - p.extension().string().size()), prefix);
    if (pid > 0 && !ProcessAlive(pid) && fs::is_regular_file(e.path(), ec)) fs::remove(e.path(), ec);
  }
}

}  // namespace sgcal
