#include "io/checksum.h"

#include <array>
#include <fstream>
#include <memory>
#include <vector>

#include <fmt/format.h>
#include <openssl/evp.h>

#include "scenes/errors.h"

namespace sgcal {
namespace {

struct Digest {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx{EVP_MD_CTX_new(), &EVP_MD_CTX_free};
  Digest() {
    if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1) throw RunError("SHA-256: OpenSSL init failed");
  }
  void Update(const char* data, size_t n) {
    if (EVP_DigestUpdate(ctx.get(), data, n) != 1) throw RunError("SHA-256: OpenSSL update failed");
  }
  std::string Hex() {
    std::array<unsigned char, EVP_MAX_MD_SIZE> md{};
    unsigned int n = 0;
    if (EVP_DigestFinal_ex(ctx.get(), md.data(), &n) != 1) throw RunError("SHA-256: OpenSSL final failed");
    std::string out;
    for (unsigned int i = 0; i < n; ++i) out += fmt::format("{:02x}", md[i]);
    return out;
  }
};

}  // namespace

std::string Sha256Hex(const std::string& bytes) {
  Digest d;
  d.Update(bytes.data(), bytes.size());
  return d.Hex();
}

std::string Sha256File(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the file to checksum it");
  Digest d;
  std::vector<char> block(1u << 20);
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const std::streamsize n = in.gcount();
    if (n > 0) d.Update(block.data(), static_cast<size_t>(n));
  }
  if (in.bad()) throw InputError(path + ": read error while checksumming");
  return d.Hex();
}

}  // namespace sgcal
