// Atomic file replacement: write to a temporary file beside the target, then
// rename it over the target (a reader sees the old file or the whole new one).
#pragma once

#include <string>

namespace sgcal {

// ".<stem>.tmp-<pid><ext>" in the target's folder (the extension kept, so
// that writers choosing a format by extension still do).
std::string TemporaryPathBeside(const std::string& path);

// Renames `tmp` to `path`; on failure removes `tmp` and throws RunError.
void CommitTemporary(const std::string& tmp, const std::string& path);

}  // namespace sgcal
