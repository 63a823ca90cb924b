#include "curve_keys.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zmq.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>
#include <vector>

namespace sph::net {
namespace {

// The 85 characters of Z85 (ZeroMQ RFC 32), in value order.
constexpr std::string_view kZ85Alphabet =
    "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#";

std::string_view trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

bool is_bare_key(std::string_view line) {
  return z85_key_problem(line).empty();
}

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  while (!text.empty()) {
    const auto end = text.find('\n');
    lines.push_back(text.substr(0, end));
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return lines;
}

std::string read_text(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    throw KeyError(path.string() + ": no such key file (make one with `sphctl keygen`)");
  if (std::filesystem::is_directory(path, ec))
    throw KeyError(path.string() + ": is a folder, expected a key file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw KeyError(path.string() + ": cannot be read (" + std::strerror(errno) + ")");
  std::ostringstream text;
  text << in.rdbuf();
  // A certificate is a few hundred bytes; anything far larger is not one.
  if (text.str().size() > 64 * 1024) throw KeyError(path.string() + ": too large for a key file");
  return text.str();
}

void write_file(const std::filesystem::path& path, const std::string& text, mode_t mode,
                bool overwrite) {
  // open(2) rather than ofstream: the mode is set at creation, so a secret key is never readable
  // by others, not even for a moment.
  const int flags = O_WRONLY | O_CREAT | (overwrite ? O_TRUNC : O_EXCL);
  const int fd = ::open(path.c_str(), flags, mode);
  if (fd < 0) {
    if (errno == EEXIST)
      throw KeyError(path.string() +
                     ": exists already; remove it first or pass --force (clients holding the old "
                     "public key will then be refused)");
    throw KeyError(path.string() + ": cannot be written (" + std::strerror(errno) + ")");
  }
  bool ok = ::fchmod(fd, mode) == 0;
  std::size_t done = 0;
  while (ok && done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n <= 0)
      ok = false;
    else
      done += static_cast<std::size_t>(n);
  }
  ok = (::close(fd) == 0) && ok;
  if (!ok) throw KeyError(path.string() + ": writing failed (" + std::strerror(errno) + ")");
}

}  // namespace

std::string z85_key_problem(std::string_view key) {
  if (key.size() != kZ85KeyLength)
    return "expected " + std::to_string(kZ85KeyLength) + " Z85 characters, got " +
           std::to_string(key.size());
  for (char c : key)
    if (kZ85Alphabet.find(c) == std::string_view::npos)
      return std::string("character '") + c + "' is not in the Z85 alphabet";
  return {};
}

KeyPair generate_key_pair() {
  if (!zmq_has("curve"))
    throw KeyError("this libzmq was built without CURVE support (zmq_has(\"curve\") is false)");
  std::array<char, kZ85KeyLength + 1> pub{}, sec{};
  if (zmq_curve_keypair(pub.data(), sec.data()) != 0)
    throw KeyError(std::string("zmq_curve_keypair failed: ") + zmq_strerror(zmq_errno()));
  return {pub.data(), sec.data()};
}

std::string public_key_of(std::string_view secret_key) {
  if (auto problem = z85_key_problem(secret_key); !problem.empty())
    throw KeyError("secret key: " + problem);
  const std::string secret(secret_key);
  std::array<char, kZ85KeyLength + 1> pub{};
  if (zmq_curve_public(pub.data(), secret.c_str()) != 0)
    throw KeyError(std::string("zmq_curve_public failed: ") + zmq_strerror(zmq_errno()));
  return pub.data();
}

std::string certificate_text(const KeyPair& keys, bool include_secret) {
  std::time_t now = std::time(nullptr);
  char stamp[32] = {};
  std::strftime(stamp, sizeof stamp, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  std::ostringstream out;
  if (include_secret) {
    out << "#   ZeroMQ CURVE secret certificate, written by sphctl keygen on " << stamp << "\n"
        << "#   Keep it on this machine only; hand out the matching .key file instead.\n";
  } else {
    out << "#   ZeroMQ CURVE public certificate, written by sphctl keygen on " << stamp << "\n"
        << "#   Safe to share: copy it to the machine that must recognise this key.\n";
  }
  out << "\nmetadata\ncurve\n    public-key = \"" << keys.public_key << "\"\n";
  if (include_secret) out << "    secret-key = \"" << keys.secret_key << "\"\n";
  return out.str();
}

KeyPair parse_certificate(std::string_view text, const std::string& origin) {
  KeyPair keys;
  std::string section;
  int line_number = 0;
  for (std::string_view raw : split_lines(text)) {
    ++line_number;
    const std::string_view line = trim(raw);
    const std::string where = origin + ":" + std::to_string(line_number) + ": ";
    if (line.empty()) continue;
    if (is_bare_key(line)) {  // before the comment test: '#' is a Z85 character
      if (!keys.public_key.empty()) throw KeyError(where + "a second key; expected one");
      keys.public_key = line;
      continue;
    }
    if (line.front() == '#') continue;
    const auto eq = line.find('=');
    if (eq == std::string_view::npos) {
      // ZPL: an unindented name opens a top-level section.
      if (raw.find_first_not_of(" \t") == 0) section = line;
      continue;
    }
    const std::string_view name = trim(line.substr(0, eq));
    std::string_view value = trim(line.substr(eq + 1));
    if (value.size() >= 2 && (value.front() == '"' || value.front() == '\'') &&
        value.back() == value.front())
      value = value.substr(1, value.size() - 2);
    if (section != "curve" || (name != "public-key" && name != "secret-key")) continue;
    if (auto problem = z85_key_problem(value); !problem.empty())
      throw KeyError(where + std::string(name) + ": " + problem);
    (name == "public-key" ? keys.public_key : keys.secret_key) = value;
  }
  if (keys.public_key.empty() && keys.secret_key.empty())
    throw KeyError(origin +
                   ": no CURVE key found (expected a `curve` section with public-key = "
                   "\"...\", as written by `sphctl keygen`)");
  if (!keys.secret_key.empty()) {
    const std::string derived = public_key_of(keys.secret_key);
    if (keys.public_key.empty())
      keys.public_key = derived;
    else if (derived != keys.public_key)
      throw KeyError(origin +
                     ": public-key does not belong to secret-key (the file was edited or "
                     "mixed from two key pairs)");
  }
  return keys;
}

KeyPair read_certificate(const std::filesystem::path& path) {
  return parse_certificate(read_text(path), path.string());
}

KeyPair read_secret_certificate(const std::filesystem::path& path) {
  KeyPair keys = read_certificate(path);
  if (keys.secret_key.empty())
    throw KeyError(path.string() +
                   ": holds no secret-key; pass the `.key_secret` file written by "
                   "`sphctl keygen`, not the public `.key` file");
  // Like ssh: a secret key others can read is not secret any more; say so rather than use it.
  struct stat info {};
  if (::stat(path.c_str(), &info) == 0 && (info.st_mode & 077) != 0) {
    std::ostringstream mode;
    mode << std::oct << (info.st_mode & 0777);
    throw KeyError(path.string() + ": secret key file is accessible by other users (mode 0" +
                   mode.str() + "); run `chmod 600 " + path.string() + "`");
  }
  return keys;
}

WrittenKeyFiles write_key_pair(const KeyPair& keys, const std::filesystem::path& dir,
                               const std::string& name, bool overwrite) {
  if (name.empty() || name.find('/') != std::string::npos || name.front() == '.')
    throw KeyError("key name '" + name + "': use a plain file name such as 'server' or 'laptop'");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw KeyError(dir.string() + ": cannot create folder (" + ec.message() + ")");
  WrittenKeyFiles files{dir / (name + ".key"), dir / (name + ".key_secret")};
  // The secret first: if it cannot be written, no orphan public key is left behind.
  write_file(files.secret_file, certificate_text(keys, true), 0600, overwrite);
  write_file(files.public_file, certificate_text(keys, false), 0644, overwrite);
  return files;
}

std::set<std::string> read_allow_list(const std::filesystem::path& path) {
  std::set<std::string> keys;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(path, ec))
      if (entry.is_regular_file(ec)) files.push_back(entry.path());
    if (ec) throw KeyError(path.string() + ": cannot list folder (" + ec.message() + ")");
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
      const std::string name = file.filename().string();
      if (name.front() == '.') continue;
      if (name.ends_with("_secret"))
        throw KeyError(file.string() +
                       ": a secret key file in an allow-list folder; allow-lists hold public "
                       "`.key` files only. Move it out (and consider that key leaked)");
      if (!name.ends_with(".key")) continue;
      keys.insert(read_certificate(file).public_key);
    }
    if (keys.empty())
      throw KeyError(path.string() + ": allow-list folder holds no `.key` public key file");
    return keys;
  }
  const std::string text = read_text(path);
  if (text.find("public-key") != std::string::npos ||
      text.find("secret-key") != std::string::npos) {
    const KeyPair cert = parse_certificate(text, path.string());
    if (!cert.secret_key.empty())
      throw KeyError(path.string() +
                     ": a secret certificate used as an allow-list; pass the "
                     "public `.key` file");
    keys.insert(cert.public_key);
    return keys;
  }
  int line_number = 0;
  for (std::string_view raw : split_lines(text)) {
    ++line_number;
    const std::string_view line = trim(raw);
    if (line.empty()) continue;
    if (is_bare_key(line)) {
      keys.insert(std::string(line));
      continue;
    }
    if (line.front() == '#') continue;
    throw KeyError(path.string() + ":" + std::to_string(line_number) + ": not a Z85 public key (" +
                   z85_key_problem(line) + ")");
  }
  if (keys.empty()) throw KeyError(path.string() + ": allow-list file holds no key");
  return keys;
}

}  // namespace sph::net
