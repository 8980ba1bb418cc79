// Fuzz target: the dataset files (io/dataset_file.h). The input bytes are
// written to DIR/manifest.json and read with ReadDatasetManifest(DIR), then
// the same file is read as a frame JSON ("sgcal-truth" / "sgcal-frame") with
// ReadFrameInfo. Bad input must end in InputError or RunError; anything else
// escaping is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/dataset_file.h"
#include "scenes/errors.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const sgcal::fuzz::TempDir dir("dataset");
  static const std::string path = dir.File("manifest.json");
  sgcal::fuzz::WriteFileOrDie(path, data, size);
  try {
    const sgcal::DatasetManifest manifest = sgcal::ReadDatasetManifest(dir.path());
    (void)manifest;
  } catch (const sgcal::InputError&) {
  } catch (const sgcal::RunError&) {
  }
  try {
    const sgcal::FrameInfo frame = sgcal::ReadFrameInfo(path);
    (void)frame;
  } catch (const sgcal::InputError&) {
  } catch (const sgcal::RunError&) {
  }
  return 0;
}
