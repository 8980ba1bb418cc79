// Fuzz target: observations files (io/observations.h, "sgcal-observations").
// The input bytes are written to a file and read with LoadObservations. Bad
// input must end in InputError or RunError; anything else escaping is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/observations.h"
#include "scenes/errors.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const sgcal::fuzz::TempDir dir("observations");
  static const std::string path = dir.File("observations.json");
  sgcal::fuzz::WriteFileOrDie(path, data, size);
  try {
    const sgcal::ObservationSet set = sgcal::LoadObservations(path);
    (void)set;
  } catch (const sgcal::InputError&) {
  } catch (const sgcal::RunError&) {
  }
  return 0;
}
