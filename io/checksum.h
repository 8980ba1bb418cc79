// SHA-256 checksums (OpenSSL's libcrypto), as lowercase hex: what dataset
// manifests record for every file and `sgcal dataset verify` checks.
#pragma once

#include <string>

namespace sgcal {

std::string Sha256Hex(const std::string& bytes);
// The file's checksum, read in 1 MiB blocks; InputError naming the file when it cannot be read.
std::string Sha256File(const std::string& path);

}  // namespace sgcal
