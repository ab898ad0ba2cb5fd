// SHA-256 (FIPS 180-4) through OpenSSL's EVP interface: of bytes in memory, and of a file read
// through an open descriptor (so that the caller hashes exactly the file it goes on to use).
// Digests are 64 lowercase hexadecimal digits, as sha256sum prints them.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace singularis::framework {

std::string sha256Hex(std::string_view bytes);

// Incremental: update() any number of times, then hex() once.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(const void* data, std::size_t n);
  std::string hex();  // the digest of everything updated so far; the object is then spent

 private:
  void* ctx_;  // EVP_MD_CTX
};

// The digest of the whole file `fd` refers to, read from offset 0 to its end with pread (the
// descriptor's offset is left alone). On a read error returns "" and says why in `why`.
std::string sha256OfDescriptor(int fd, std::string& why);

// Whether `s` has the form of a digest: 64 characters 0-9a-f.
bool isSha256Hex(std::string_view s);

}  // namespace singularis::framework
