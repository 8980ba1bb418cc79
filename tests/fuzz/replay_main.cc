// Replays fuzz inputs without libFuzzer, so the corpora and the crashes found
// run as ordinary tests in every build (gcc included):
//   <target>_fuzz_replay FILE_OR_FOLDER...
// runs LLVMFuzzerTestOneInput once on every file given and on every file in
// the folders given (recursively, in name order; dot files and README.md are
// skipped). The limits of the fuzzing runs hold here too: an input that takes
// longer than -timeout=S seconds (default 10), or after which the peak RSS of
// the process exceeds -rss_limit_mb=M (default 2048), is a failure. Exit
// status 1 when an exception escaped the target or a limit was passed on any
// input (each one is named on stderr), 2 on a path that does not exist or
// cannot be read; a crash or a sanitizer report ends the program as it would
// in libFuzzer.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

bool Skipped(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.empty() || name[0] == '.' || name == "README.md";
}

long PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024;  // kB on Linux
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<fs::path> files;
  double timeout_s = 10.0;
  long rss_limit_mb = 2048;
  for (int i = 1; i < argc; ++i) {
    const std::string a(argv[i]);
    if (a.rfind("-timeout=", 0) == 0) {
      timeout_s = std::atof(a.c_str() + 9);
      continue;
    }
    if (a.rfind("-rss_limit_mb=", 0) == 0) {
      rss_limit_mb = std::atol(a.c_str() + 14);
      continue;
    }
    if (a.size() > 1 && a[0] == '-') {
      std::fprintf(stderr, "%s: unknown option (only -timeout=S and -rss_limit_mb=M)\n", argv[i]);
      return 2;
    }
    const fs::path arg(a);
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      for (fs::recursive_directory_iterator it(arg, ec), end; !ec && it != end; it.increment(ec))
        if (it->is_regular_file(ec) && !Skipped(it->path())) files.push_back(it->path());
      if (ec) {
        std::fprintf(stderr, "%s: cannot list the folder (%s)\n", argv[i], ec.message().c_str());
        return 2;
      }
    } else if (fs::is_regular_file(arg, ec)) {
      files.push_back(arg);
    } else {
      std::fprintf(stderr, "%s: no such file or folder\n", argv[i]);
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  int escaped = 0, over_limit = 0;
  bool rss_checked = true;  // false once the peak RSS has passed the limit: it cannot tell about later inputs
  for (const fs::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) {
      std::fprintf(stderr, "%s: cannot read\n", file.c_str());
      return 2;
    }
    const auto start = std::chrono::steady_clock::now();
    try {
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: exception escaped: %s\n", file.c_str(), e.what());
      ++escaped;
    } catch (...) {
      std::fprintf(stderr, "%s: exception of unknown type escaped\n", file.c_str());
      ++escaped;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (seconds > timeout_s) {
      std::fprintf(stderr, "%s: took %.1f s (limit %.1f s, -timeout=)\n", file.c_str(), seconds, timeout_s);
      ++over_limit;
    }
    if (const long rss = PeakRssMb(); rss_checked && rss > rss_limit_mb) {
      std::fprintf(stderr, "%s: peak RSS %ld MB (limit %ld MB, -rss_limit_mb=)\n", file.c_str(), rss, rss_limit_mb);
      ++over_limit;
      rss_checked = false;
    }
  }
  std::printf("%zu inputs replayed, %d with an escaped exception, %d over the time or memory limit\n", files.size(),
              escaped, over_limit);
  return escaped == 0 && over_limit == 0 ? 0 : 1;
}
