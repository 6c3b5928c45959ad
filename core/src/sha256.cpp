#include "gerosim/core/sha256.hpp"

#include <fmt/format.h>
#include <openssl/evp.h>

#include <fstream>
#include <memory>

#include "gerosim/core/error.hpp"

namespace gerosim {

namespace {

using Context = std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)>;

Context start() {
  Context context(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!context || EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr) != 1)
    throw IoError("OpenSSL could not start a SHA-256 digest");
  return context;
}

std::string finish(Context& context) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_DigestFinal_ex(context.get(), digest, &length);
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

}  // namespace

struct Sha256::Impl {
  Context context = start();
};
Sha256::Sha256() : impl_(std::make_unique<Impl>()) {}
Sha256::~Sha256() = default;
void Sha256::update(const void* data, std::size_t size) { EVP_DigestUpdate(impl_->context.get(), data, size); }
std::string Sha256::hex() { return finish(impl_->context); }

std::string sha256_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("{}: cannot open to hash", path.string()));
  Context context = start();
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof buffer);
    if (in.gcount() > 0) EVP_DigestUpdate(context.get(), buffer, static_cast<std::size_t>(in.gcount()));
  }
  return finish(context);
}

std::string sha256_text(std::string_view text) {
  Context context = start();
  EVP_DigestUpdate(context.get(), text.data(), text.size());
  return finish(context);
}

}  // namespace gerosim
