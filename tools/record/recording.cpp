#include "recording.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>
#include <zstd.h>

#include <array>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cstring>

#include "topics.h"

namespace sph::rec {

static_assert(std::endian::native == std::endian::little,
              "the recording format is little-endian, written with memcpy");

namespace {

constexpr char kFileMagic[8] = {'S', 'P', 'H', 'R', 'E', 'C', '\r', '\n'};
constexpr char kRecordSync[4] = {'S', 'P', 'H', 'R'};
constexpr char kTrailerMagic[8] = {'S', 'P', 'H', 'R', 'I', 'D', 'X', '\n'};
constexpr std::uint8_t kKindMessage = 1;
constexpr std::uint8_t kKindIndex = 2;
constexpr std::uint8_t kStored = 0;
constexpr std::uint8_t kZstd = 1;
constexpr std::uint32_t kFlagZstd = 1;
// A record body beyond this is not something sph-server publishes (a million-particle frame with
// speed is 16 MB): such a length means a damaged header.
constexpr std::uint32_t kMaxBody = 1u << 30;

template <typename T>
void put(char* at, T value) {
  std::memcpy(at, &value, sizeof value);
}
template <typename T>
T get(const char* at) {
  T value;
  std::memcpy(&value, at, sizeof value);
  return value;
}

struct RecordHeader {
  std::uint8_t kind = 0, compression = 0;
  std::uint16_t topic_length = 0;
  std::uint32_t stored = 0, raw = 0;
  double wall = 0, sim = 0;
  std::uint64_t frame = 0;
  std::uint32_t body_crc = 0;
};

void encode_header(const RecordHeader& h, char* out) {
  std::memcpy(out, kRecordSync, 4);
  put(out + 4, h.kind);
  put(out + 5, h.compression);
  put(out + 6, h.topic_length);
  put(out + 8, h.stored);
  put(out + 12, h.raw);
  put(out + 16, h.wall);
  put(out + 24, h.sim);
  put(out + 32, h.frame);
  put(out + 40, h.body_crc);
  put(out + 44, crc32(std::string_view(out, 44)));
}

bool decode_header(const char* in, RecordHeader& h) {
  if (std::memcmp(in, kRecordSync, 4) != 0) return false;
  if (get<std::uint32_t>(in + 44) != crc32(std::string_view(in, 44))) return false;
  h.kind = get<std::uint8_t>(in + 4);
  h.compression = get<std::uint8_t>(in + 5);
  h.topic_length = get<std::uint16_t>(in + 6);
  h.stored = get<std::uint32_t>(in + 8);
  h.raw = get<std::uint32_t>(in + 12);
  h.wall = get<double>(in + 16);
  h.sim = get<double>(in + 24);
  h.frame = get<std::uint64_t>(in + 32);
  h.body_crc = get<std::uint32_t>(in + 40);
  return h.stored <= kMaxBody && h.raw <= kMaxBody;
}

std::string topic_name(TopicCode code) {
  switch (code) {
    case TopicCode::plain:
      return std::string(net::kTopicParticles);
    case TopicCode::speed:
      return std::string(net::kTopicParticlesSpeed);
    case TopicCode::mesh:
      return std::string(net::kTopicMesh);
    case TopicCode::state:
      return std::string(net::kTopicState);
    case TopicCode::other:
      break;
  }
  return {};
}

std::string system_error(const std::filesystem::path& path, std::string_view action, int err) {
  std::string reason = std::strerror(err);
  if (err == ENOSPC) reason += " (disk full)";
  return std::string(action) + " " + path.string() + ": " + reason;
}

// Protocol buffer wire format (developers.google.com/protocol-buffers/docs/encoding): varint keys,
// wire types 0 varint, 1 fixed64, 2 length-delimited, 5 fixed32.
bool read_varint(std::string_view b, std::size_t& at, std::uint64_t& out) {
  out = 0;
  for (int shift = 0; shift < 64 && at < b.size(); shift += 7) {
    const auto byte = static_cast<std::uint8_t>(b[at++]);
    out |= std::uint64_t(byte & 0x7f) << shift;
    if (!(byte & 0x80)) return true;
  }
  return false;
}

}  // namespace

TopicCode topic_code(std::string_view topic) {
  if (topic == net::kTopicParticles) return TopicCode::plain;
  if (topic == net::kTopicParticlesSpeed) return TopicCode::speed;
  if (topic == net::kTopicMesh) return TopicCode::mesh;
  if (topic == net::kTopicState) return TopicCode::state;
  return TopicCode::other;
}

std::uint32_t crc32(std::string_view bytes, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (char ch : bytes) crc = table[(crc ^ static_cast<std::uint8_t>(ch)) & 0xff] ^ (crc >> 8);
  return ~crc;
}

void scan_frame_and_time(std::string_view topic, std::string_view body, std::uint64_t& frame,
                         double& sim_time) {
  frame = 0;
  sim_time = 0;
  // ParticleFrame and MeshFrame: frame = 2, sim_time = 3. State: frame = 6, sim_time = 7.
  const bool state = topic == net::kTopicState;
  const std::uint32_t frame_field = state ? 6 : 2, time_field = state ? 7 : 3;
  std::size_t at = 0;
  while (at < body.size()) {
    std::uint64_t key = 0, value = 0;
    if (!read_varint(body, at, key)) return;
    const auto field = static_cast<std::uint32_t>(key >> 3);
    switch (key & 7) {
      case 0:
        if (!read_varint(body, at, value)) return;
        if (field == frame_field) frame = value;
        break;
      case 1:
        if (at + 8 > body.size()) return;
        if (field == time_field) sim_time = get<double>(body.data() + at);
        at += 8;
        break;
      case 2:
        if (!read_varint(body, at, value) || value > body.size() - at) return;
        at += value;
        break;
      case 5:
        at += 4;
        break;
      default:
        return;
    }
  }
}

// --- Writer --------------------------------------------------------------------------------------

struct RecordingWriter::Zstd {
  ZSTD_CCtx* ctx = ZSTD_createCCtx();
  ~Zstd() { ZSTD_freeCCtx(ctx); }
};

RecordingWriter::RecordingWriter(const std::filesystem::path& path, WriterOptions options)
    : path_(path), options_(options) {
  if (options_.zstd_level < 0 || options_.zstd_level > ZSTD_maxCLevel())
    throw RecordingError("zstd level " + std::to_string(options_.zstd_level) +
                         " out of range [0, " + std::to_string(ZSTD_maxCLevel()) + "]");
  if (options_.protocol_version == 0) options_.protocol_version = net::kProtocolVersion;
  if (options_.size_limit != 0 && options_.size_limit < 4096)
    throw RecordingError("size limit of " + std::to_string(options_.size_limit) +
                         " bytes is too small for a recording (at least 4096)");
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw RecordingError(system_error(path, "cannot create", errno));
  if (options_.zstd_level > 0) zstd_ = std::make_unique<Zstd>();
  char header[kFileHeaderSize] = {};
  std::memcpy(header, kFileMagic, 8);
  put(header + 8, kFormatVersion);
  put(header + 12, options_.protocol_version);
  put(header + 16, options_.zstd_level > 0 ? kFlagZstd : 0u);
  put(header + 20, static_cast<std::uint32_t>(kFileHeaderSize));
  put(header + 24, std::chrono::duration<double>(
                       std::chrono::system_clock::now().time_since_epoch())
                       .count());
  const void* parts[] = {header};
  const std::size_t sizes[] = {sizeof header};
  if (!write_all(parts, sizes, 1)) {
    const std::string why = error_;
    ::close(fd_);
    fd_ = -1;
    throw RecordingError(why);
  }
}

RecordingWriter::~RecordingWriter() {
  close();
}

void RecordingWriter::fail(const std::string& what) {
  error_ = what;
  stopped_ = AppendStatus::failed;
}

bool RecordingWriter::write_all(const void* const* parts, const std::size_t* sizes, int count) {
  std::array<iovec, 4> iov{};
  std::size_t total = 0;
  for (int i = 0; i < count; ++i) {
    iov[i] = {const_cast<void*>(parts[i]), sizes[i]};
    total += sizes[i];
  }
  int first = 0;
  std::size_t done = 0;
  while (done < total) {
    const ssize_t n = ::writev(fd_, iov.data() + first, count - first);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(system_error(path_, "cannot write to", errno));
      return false;
    }
    if (n == 0) {
      fail(system_error(path_, "cannot write to", EIO));
      return false;
    }
    done += static_cast<std::size_t>(n);
    offset_ += static_cast<std::uint64_t>(n);
    // Partial write: skip what went out and go on with the rest.
    std::size_t left = static_cast<std::size_t>(n);
    while (first < count && left >= iov[first].iov_len) left -= iov[first++].iov_len;
    if (first < count) {
      iov[first].iov_base = static_cast<char*>(iov[first].iov_base) + left;
      iov[first].iov_len -= left;
    }
  }
  return true;
}

AppendStatus RecordingWriter::append(std::string_view topic, std::string_view body,
                                     double wall_time) {
  if (fd_ < 0) return stopped_ == AppendStatus::ok ? AppendStatus::failed : stopped_;
  if (stopped_ != AppendStatus::ok) return stopped_;
  if (topic.size() > 0xffff || body.size() > kMaxBody) {
    fail("a message of " + std::to_string(body.size()) + " bytes on topic '" +
         std::string(topic.substr(0, 64)) + "' is beyond what a recording holds");
    close();
    return stopped_;
  }
  RecordHeader h;
  h.kind = kKindMessage;
  h.topic_length = static_cast<std::uint16_t>(topic.size());
  h.raw = static_cast<std::uint32_t>(body.size());
  h.wall = wall_time;
  scan_frame_and_time(topic, body, h.frame, h.sim);
  std::string_view stored = body;
  if (zstd_) {
    scratch_.resize(ZSTD_compressBound(body.size()));
    const std::size_t n = ZSTD_compressCCtx(zstd_->ctx, scratch_.data(), scratch_.size(),
                                            body.data(), body.size(), options_.zstd_level);
    // Bodies zstd cannot shrink are stored as they are.
    if (!ZSTD_isError(n) && n < body.size()) {
      stored = std::string_view(scratch_.data(), n);
      h.compression = kZstd;
    }
  }
  h.stored = static_cast<std::uint32_t>(stored.size());
  h.body_crc = crc32(stored, crc32(topic));
  const std::uint64_t size = kRecordHeaderSize + topic.size() + stored.size();
  if (options_.size_limit) {
    const std::uint64_t index_after =
        kRecordHeaderSize + (index_.size() + 1) * kIndexEntrySize + kTrailerSize;
    if (offset_ + size + index_after > options_.size_limit) {
      stopped_ = AppendStatus::size_limit;
      error_ = "size limit of " + std::to_string(options_.size_limit) + " bytes reached";
      close();
      return stopped_;
    }
  }
  char header[kRecordHeaderSize];
  encode_header(h, header);
  const std::uint64_t at = offset_;
  const void* parts[] = {header, topic.data(), stored.data()};
  const std::size_t sizes[] = {sizeof header, topic.size(), stored.size()};
  if (!write_all(parts, sizes, 3)) {
    close();
    return stopped_;
  }
  index_.push_back({at, wall_time, h.sim, h.frame, topic_code(topic)});
  raw_bytes_ += body.size();
  return AppendStatus::ok;
}

void RecordingWriter::close() {
  if (fd_ < 0) return;
  if (stopped_ != AppendStatus::failed) {
    std::string payload(index_.size() * kIndexEntrySize, '\0');
    for (std::size_t i = 0; i < index_.size(); ++i) {
      char* e = payload.data() + i * kIndexEntrySize;
      put(e, index_[i].offset);
      put(e + 8, index_[i].wall_time);
      put(e + 16, index_[i].sim_time);
      put(e + 24, index_[i].frame);
      put(e + 32, static_cast<std::uint8_t>(index_[i].topic));
    }
    RecordHeader h;
    h.kind = kKindIndex;
    h.stored = h.raw = static_cast<std::uint32_t>(payload.size());
    h.frame = index_.size();
    h.body_crc = crc32(payload);
    char header[kRecordHeaderSize];
    encode_header(h, header);
    char trailer[kTrailerSize];
    put(trailer, offset_);
    std::memcpy(trailer + 8, kTrailerMagic, 8);
    const void* parts[] = {header, payload.data(), trailer};
    const std::size_t sizes[] = {sizeof header, payload.size(), sizeof trailer};
    write_all(parts, sizes, 3);
  }
  ::close(fd_);
  fd_ = -1;
}

// --- Reader --------------------------------------------------------------------------------------

RecordingReader::RecordingReader(const std::filesystem::path& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw RecordingError(system_error(path, "cannot open", errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw RecordingError(system_error(path, "cannot read", errno));
  const auto size = static_cast<std::uint64_t>(st.st_size);
  char header[kFileHeaderSize];
  if (size < 8 || !pread_all(header, 8, 0) || std::memcmp(header, kFileMagic, 8) != 0) {
    ::close(fd_);
    throw RecordingError(path.string() +
                         " is not an sph recording (it does not start with the SPHREC magic; "
                         "see docs/recording.md)");
  }
  if (size < kFileHeaderSize || !pread_all(header, kFileHeaderSize, 0)) {
    ::close(fd_);
    throw RecordingError(path.string() + " is cut off inside its header (" + std::to_string(size) +
                         " bytes)");
  }
  format_version_ = get<std::uint32_t>(header + 8);
  protocol_version_ = get<std::uint32_t>(header + 12);
  compressed_ = get<std::uint32_t>(header + 16) & kFlagZstd;
  if (format_version_ != kFormatVersion) {
    ::close(fd_);
    throw RecordingError(path.string() + " has recording format version " +
                         std::to_string(format_version_) + "; this build reads version " +
                         std::to_string(kFormatVersion));
  }
  if (!read_index(size)) scan(size);
  if (records_.empty()) {
    ::close(fd_);
    throw RecordingError(path.string() + " holds no whole record (" + std::to_string(size) +
                         " bytes: cut off before the first message was written)");
  }
}

RecordingReader::~RecordingReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool RecordingReader::pread_all(void* out, std::size_t size, std::uint64_t offset) const {
  auto* p = static_cast<char*>(out);
  while (size > 0) {
    const ssize_t n = ::pread(fd_, p, size, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<std::size_t>(n);
    offset += static_cast<std::uint64_t>(n);
  }
  return true;
}

bool RecordingReader::read_index(std::uint64_t file_size) {
  if (file_size < kFileHeaderSize + kRecordHeaderSize + kTrailerSize) return false;
  char trailer[kTrailerSize];
  if (!pread_all(trailer, kTrailerSize, file_size - kTrailerSize)) return false;
  if (std::memcmp(trailer + 8, kTrailerMagic, 8) != 0) return false;
  const auto at = get<std::uint64_t>(trailer);
  if (at < kFileHeaderSize || at + kRecordHeaderSize + kTrailerSize > file_size) return false;
  char raw[kRecordHeaderSize];
  RecordHeader h;
  if (!pread_all(raw, kRecordHeaderSize, at) || !decode_header(raw, h) || h.kind != kKindIndex)
    return false;
  if (at + kRecordHeaderSize + h.stored + kTrailerSize != file_size ||
      h.stored % kIndexEntrySize != 0)
    return false;
  std::string payload(h.stored, '\0');
  if (!pread_all(payload.data(), payload.size(), at + kRecordHeaderSize)) return false;
  if (crc32(payload) != h.body_crc) return false;
  std::vector<RecordInfo> records(payload.size() / kIndexEntrySize);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const char* e = payload.data() + i * kIndexEntrySize;
    RecordInfo& r = records[i];
    r.offset = get<std::uint64_t>(e);
    r.wall_time = get<double>(e + 8);
    r.sim_time = get<double>(e + 16);
    r.frame = get<std::uint64_t>(e + 24);
    if (r.offset < kFileHeaderSize || r.offset + kRecordHeaderSize > at) return false;
    r.topic = topic_name(static_cast<TopicCode>(get<std::uint8_t>(e + 32)));
    if (r.topic.empty()) {
      char rh[kRecordHeaderSize];
      RecordHeader other;
      if (!pread_all(rh, kRecordHeaderSize, r.offset) || !decode_header(rh, other)) return false;
      r.topic.resize(other.topic_length);
      if (!pread_all(r.topic.data(), r.topic.size(), r.offset + kRecordHeaderSize)) return false;
    }
  }
  records_ = std::move(records);
  complete_ = true;
  return true;
}

void RecordingReader::scan(std::uint64_t file_size) {
  std::uint64_t at = kFileHeaderSize;
  while (at + kRecordHeaderSize <= file_size) {
    char raw[kRecordHeaderSize];
    RecordHeader h;
    if (!pread_all(raw, kRecordHeaderSize, at) || !decode_header(raw, h)) break;
    const std::uint64_t end = at + kRecordHeaderSize + h.topic_length + h.stored;
    if (end > file_size || h.kind != kKindMessage) break;
    RecordInfo r;
    r.offset = at;
    r.wall_time = h.wall;
    r.sim_time = h.sim;
    r.frame = h.frame;
    r.topic.resize(h.topic_length);
    if (!pread_all(r.topic.data(), r.topic.size(), at + kRecordHeaderSize)) break;
    records_.push_back(std::move(r));
    at = end;
  }
  dropped_tail_ = file_size - at;
}

std::string RecordingReader::read(std::size_t i) const {
  if (i >= records_.size())
    throw RecordingError(path_.string() + ": record " + std::to_string(i) + " beyond the " +
                         std::to_string(records_.size()) + " records");
  const RecordInfo& r = records_[i];
  char raw[kRecordHeaderSize];
  RecordHeader h;
  const auto damaged = [&](std::string_view what) {
    return RecordingError(path_.string() + ": record " + std::to_string(i) + " at byte " +
                          std::to_string(r.offset) + " is damaged (" + std::string(what) + ")");
  };
  if (!pread_all(raw, kRecordHeaderSize, r.offset) || !decode_header(raw, h) ||
      h.kind != kKindMessage)
    throw damaged("bad record header");
  std::string stored(h.topic_length + std::size_t{h.stored}, '\0');
  if (!pread_all(stored.data(), stored.size(), r.offset + kRecordHeaderSize))
    throw damaged("file ends inside it");
  if (crc32(stored) != h.body_crc) throw damaged("checksum mismatch");
  stored.erase(0, h.topic_length);
  if (h.compression == kStored) return stored;
  if (h.compression != kZstd) throw damaged("unknown compression " + std::to_string(h.compression));
  std::string body(h.raw, '\0');
  const std::size_t n = ZSTD_decompress(body.data(), body.size(), stored.data(), stored.size());
  if (ZSTD_isError(n) || n != h.raw) throw damaged("zstd data does not decompress");
  return body;
}

}  // namespace sph::rec
