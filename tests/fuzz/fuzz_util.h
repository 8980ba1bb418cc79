// Helpers shared by the fuzz targets: the readers under test take paths, so
// each target writes the input bytes to a file in a per-process temporary
// folder (under /dev/shm when it exists: no disk I/O per execution).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace sgcal::fuzz {

// A folder made once per process ("<base>/sgcal-fuzz-<name>-XXXXXX") and
// removed at exit.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    std::error_code ec;
    const std::string base = std::filesystem::is_directory("/dev/shm", ec) && access("/dev/shm", W_OK) == 0
                                 ? std::string("/dev/shm")
                                 : std::filesystem::temp_directory_path().string();
    std::string templ = base + "/sgcal-fuzz-" + name + "-XXXXXX";
    if (mkdtemp(templ.data()) == nullptr) {
      std::perror(templ.c_str());
      std::abort();
    }
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Replaces `path` with exactly `size` bytes; aborts when it cannot (a broken
// harness, not a finding in the reader).
inline void WriteFileOrDie(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
}

}  // namespace sgcal::fuzz
