#include "io/atomic_file.h"

#include <unistd.h>

#include <filesystem>

#include <fmt/format.h>

#include "scenes/errors.h"

namespace sgcal {

namespace fs = std::filesystem;

std::string TemporaryPathBeside(const std::string& path) {
  const fs::path p(path);
  return (p.parent_path() / fmt::format(".{}.tmp-{}{}", p.stem().string(), getpid(), p.extension().string())).string();
}

void CommitTemporary(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw RunError(fmt::format("{}: cannot write ({})", path, ec.message()));
  }
}

}  // namespace sgcal
