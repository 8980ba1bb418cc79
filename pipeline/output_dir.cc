#include "pipeline/output_dir.h"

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
  if (!fs::exists(path) || !fs::exists("/usr/bin/python3")) {
    LogInfo("plot {} skipped: needs /usr/bin/python3 and {}", script, path.string());
    return false;
  }
  std::string cmd = "/usr/bin/python3 '" + path.string() + "'";
  for (const std::string& a : args) cmd += " '" + a + "'";
  cmd += " 1>&2";
  if (std::system(cmd.c_str()) != 0) {
    LogInfo("plot {} could not be made (is python3-matplotlib installed?)", script);
    return false;
  }
  return true;
}

}  // namespace sgcal
