// Recordings of what sph-server publishes: the wire messages ([topic][body] of proto/sph.proto),
// each in a length-prefixed record with its time stamps, an index at the end for seeking, and a
// header naming the format and protocol versions. The byte layout is docs/recording.md.
//
// Writing goes straight to the file descriptor, one write per record, so a process that dies
// leaves whole records behind plus at most one partial record; the reader then rebuilds the index
// by scanning and drops the partial record (tests/recording/recording_format_test.cpp).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sph::rec {

// A recording that cannot be written or read. The message names the file and what was wrong.
class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint32_t kFormatVersion = 1;
inline constexpr std::size_t kFileHeaderSize = 32;
inline constexpr std::size_t kRecordHeaderSize = 48;
inline constexpr std::size_t kIndexEntrySize = 40;
inline constexpr std::size_t kTrailerSize = 16;

// Topic codes in the index (0: another topic, read from the record's header).
enum class TopicCode : std::uint8_t { other = 0, plain = 1, speed = 2, mesh = 3, state = 4 };
TopicCode topic_code(std::string_view topic);

struct WriterOptions {
  int zstd_level = 0;            // 0: bodies stored as they are; 1..19: zstd at that level
  std::uint64_t size_limit = 0;  // bytes the file may reach (index included); 0: no limit
  std::uint32_t protocol_version = 0;  // 0: this build's net::kProtocolVersion
};

enum class AppendStatus {
  ok,
  size_limit,  // the record would take the file past the limit: it was not written, file closed
  failed,      // the write failed (error() says why): the file is closed as far as it can be
};

class RecordingWriter {
 public:
  // Creates or truncates `path` and writes the header. Throws RecordingError naming the path and
  // the system's reason (no such folder, permission denied, disk full, ...).
  RecordingWriter(const std::filesystem::path& path, WriterOptions options = {});
  ~RecordingWriter();  // close()
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Appends one published message; `wall_time` is seconds since the recording started. The frame
  // counter and simulated time for the index are read from the body (fields 2 and 3 of the
  // frames, 6 and 7 of State). After size_limit or failed every further append returns the same.
  AppendStatus append(std::string_view topic, std::string_view body, double wall_time);

  // Writes the index and the trailer, then closes. Safe to call more than once.
  void close();

  bool is_open() const { return fd_ >= 0; }
  const std::string& error() const { return error_; }
  std::uint64_t bytes_written() const { return offset_; }
  std::uint64_t records() const { return index_.size(); }
  std::uint64_t raw_bytes() const { return raw_bytes_; }  // bodies before compression
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Entry {
    std::uint64_t offset;
    double wall_time, sim_time;
    std::uint64_t frame;
    TopicCode topic;
  };
  bool write_all(const void* const* parts, const std::size_t* sizes, int count);
  void fail(const std::string& what);

  std::filesystem::path path_;
  WriterOptions options_;
  int fd_ = -1;
  std::uint64_t offset_ = 0;
  std::uint64_t raw_bytes_ = 0;
  std::vector<Entry> index_;
  std::string error_;
  AppendStatus stopped_ = AppendStatus::ok;
  struct Zstd;
  std::unique_ptr<Zstd> zstd_;
  std::string scratch_;
};

struct RecordInfo {
  std::uint64_t offset = 0;  // of the record header in the file
  double wall_time = 0;      // s since the recording started
  double sim_time = 0;       // s, from the message
  std::uint64_t frame = 0;   // from the message
  std::string topic;
};

class RecordingReader {
 public:
  // Opens and checks the header, then reads the index (or, for a file that was not closed, scans
  // the records and keeps every whole one). Throws RecordingError for a missing file, a foreign
  // file (wrong magic), a newer format version, a file cut off inside its header, or one with no
  // whole record.
  explicit RecordingReader(const std::filesystem::path& path);
  ~RecordingReader();
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  const std::vector<RecordInfo>& records() const { return records_; }
  std::uint32_t protocol_version() const { return protocol_version_; }
  std::uint32_t format_version() const { return format_version_; }
  bool compressed() const { return compressed_; }
  // True when the file ends with its index (closed cleanly); false when it was recovered by a scan.
  bool complete() const { return complete_; }
  // For a recovered file: how many bytes at the end were not a whole record.
  std::uint64_t dropped_tail_bytes() const { return dropped_tail_; }
  const std::filesystem::path& path() const { return path_; }

  // The body of record `i`, decompressed. Throws RecordingError when its checksum does not match.
  std::string read(std::size_t i) const;

 private:
  void scan(std::uint64_t file_size);
  bool read_index(std::uint64_t file_size);
  bool pread_all(void* out, std::size_t size, std::uint64_t offset) const;

  std::filesystem::path path_;
  int fd_ = -1;
  std::uint32_t protocol_version_ = 0, format_version_ = 0;
  bool compressed_ = false;
  bool complete_ = false;
  std::uint64_t dropped_tail_ = 0;
  std::vector<RecordInfo> records_;
};

// CRC-32 (IEEE 802.3 polynomial, as zlib and PNG use), for the record checksums.
std::uint32_t crc32(std::string_view bytes, std::uint32_t crc = 0);

// Frame counter and simulated time of a published body (see RecordingWriter::append); zeros when
// the body does not carry them.
void scan_frame_and_time(std::string_view topic, std::string_view body, std::uint64_t& frame,
                         double& sim_time);

}  // namespace sph::rec
