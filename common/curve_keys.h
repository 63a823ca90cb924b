// CURVE key pairs and the files they live in.
//
// Key files use the ZeroMQ certificate format (czmq's zcert, ZPL text): a `curve` section holding
// `public-key = "<40 Z85 characters>"` and, in the secret file only, `secret-key = "..."`.
// `write_key_pair(dir, name)` writes two files, as zcert_save does:
//   <dir>/<name>.key         the public certificate: give it to the other side
//   <dir>/<name>.key_secret  public and secret key, mode 0600: never leaves this machine
// Readers also accept a bare 40-character Z85 key on a line of its own (what `zmq_curve_keypair`
// prints), so keys made with other ZeroMQ tools work too.
#pragma once

#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>

namespace sph::net {

// A key file or allow-list that cannot be used. The message names the file and what was wrong.
class KeyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Z85 text of a 32-byte Curve25519 key: 40 characters.
inline constexpr std::size_t kZ85KeyLength = 40;

struct KeyPair {
  std::string public_key;  // Z85, 40 characters
  std::string secret_key;  // Z85, 40 characters; empty for a public certificate
};

// Empty when `key` is 40 characters of the Z85 alphabet (RFC 32), otherwise what is wrong.
std::string z85_key_problem(std::string_view key);

// A fresh key pair from libzmq (needs libzmq built with CURVE: throws KeyError otherwise).
KeyPair generate_key_pair();

// The public key that belongs to a secret key (throws KeyError on a malformed key).
std::string public_key_of(std::string_view secret_key);

// Text of a certificate file; with `include_secret` the secret key is written too.
std::string certificate_text(const KeyPair& keys, bool include_secret);

// Parses certificate text (or a bare Z85 key). `origin` names the source in error messages.
// Checks both keys' syntax and that the secret key (if present) matches the public key.
KeyPair parse_certificate(std::string_view text, const std::string& origin);

// Reads a public or secret certificate file.
KeyPair read_certificate(const std::filesystem::path& path);
// Reads a secret certificate and insists on the secret key (its public key is checked against it).
KeyPair read_secret_certificate(const std::filesystem::path& path);

struct WrittenKeyFiles {
  std::filesystem::path public_file;
  std::filesystem::path secret_file;
};

// Writes <dir>/<name>.key and <dir>/<name>.key_secret (0600). Refuses to overwrite existing files
// unless `overwrite`: replacing a key pair locks out everyone who holds the old public key.
WrittenKeyFiles write_key_pair(const KeyPair& keys, const std::filesystem::path& dir,
                               const std::string& name, bool overwrite = false);

// An allow-list of client public keys, from a file or a folder:
// - a folder: every regular file in it is a public certificate (`*.key`, as made by keygen;
//   hidden files are skipped). A `*_secret` file there is an error: allow-lists hold public keys
//   only, and a secret key lying in a shared folder is a leak worth stopping for.
// - a file: a certificate, or a list of bare Z85 keys one per line (`#` starts a comment).
// An allow-list that yields no key is an error too (it would lock everyone out silently).
std::set<std::string> read_allow_list(const std::filesystem::path& path);

}  // namespace sph::net
