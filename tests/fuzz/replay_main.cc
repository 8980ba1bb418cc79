// Replays fuzz inputs without libFuzzer, so the corpora and the crashes found
// run as ordinary tests in every build (gcc included):
//   <target>_fuzz_replay FILE_OR_FOLDER...
// runs LLVMFuzzerTestOneInput once on every file given and on every file in
// the folders given (recursively, in name order; dot files and README.md are
// skipped). Exit status 1 when an exception escaped the target on any input
// (each one is named on stderr), 2 on a path that does not exist or cannot be
// read; a crash or a sanitizer report ends the program as it would in libFuzzer.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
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

}  // namespace

int main(int argc, char** argv) {
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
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
  int escaped = 0;
  for (const fs::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) {
      std::fprintf(stderr, "%s: cannot read\n", file.c_str());
      return 2;
    }
    try {
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: exception escaped: %s\n", file.c_str(), e.what());
      ++escaped;
    } catch (...) {
      std::fprintf(stderr, "%s: exception of unknown type escaped\n", file.c_str());
      ++escaped;
    }
  }
  std::printf("%zu inputs replayed, %d with an escaped exception\n", files.size(), escaped);
  return escaped == 0 ? 0 : 1;
}
