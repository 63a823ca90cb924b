// The recording format (docs/recording.md): round trips with and without zstd, the index, a file
// cut off at any byte of its last record, foreign and damaged files, the size limit, and write
// failures (an unwritable path, a full disk via /dev/full).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "recorder.h"
#include "recording.h"
#include "sph.pb.h"
#include "topics.h"

namespace sph::rec {
namespace {

namespace fs = std::filesystem;

fs::path temp_file(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sph_rec_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string frame_body(std::uint64_t frame, double t, std::size_t n, unsigned seed) {
  v1::ParticleFrame f;
  f.set_protocol_version(net::kProtocolVersion);
  f.set_frame(frame);
  f.set_sim_time(t);
  f.set_particle_count(static_cast<std::uint32_t>(n));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<float> pos(n * 3), speed(n);
  for (float& v : pos) v = u(rng);
  for (float& v : speed) v = u(rng);
  f.set_positions(pos.data(), pos.size() * 4);
  f.set_speed(speed.data(), speed.size() * 4);
  return f.SerializeAsString();
}

std::string state_body(std::uint64_t revision, std::uint64_t frame, double t) {
  v1::State s;
  s.set_protocol_version(net::kProtocolVersion);
  s.set_revision(revision);
  s.set_frame(frame);
  s.set_sim_time(t);
  s.set_scene_name("test scene");
  return s.SerializeAsString();
}

struct Written {
  std::vector<std::string> topics, bodies;
};

Written write_sample(const fs::path& path, WriterOptions options, int frames = 5) {
  Written w;
  RecordingWriter writer(path, options);
  const auto add = [&](std::string_view topic, std::string body, double wall) {
    EXPECT_EQ(writer.append(topic, body, wall), AppendStatus::ok) << writer.error();
    w.topics.emplace_back(topic);
    w.bodies.push_back(std::move(body));
  };
  add(net::kTopicState, state_body(1, 0, 0.0), 0.0);
  for (int i = 0; i < frames; ++i)
    add(net::kTopicParticlesSpeed, frame_body(10 + i, 0.01 * i, 200, i), 0.1 * i);
  writer.close();
  return w;
}

class RecordingFormat : public ::testing::TestWithParam<int> {};

TEST_P(RecordingFormat, RoundTripKeepsEveryMessageAndItsStamps) {
  const fs::path path = temp_file("roundtrip.sphrec");
  WriterOptions options;
  options.zstd_level = GetParam();
  const Written w = write_sample(path, options);
  const RecordingReader reader(path);
  EXPECT_TRUE(reader.complete());
  EXPECT_EQ(reader.compressed(), GetParam() > 0);
  EXPECT_EQ(reader.protocol_version(), net::kProtocolVersion);
  ASSERT_EQ(reader.records().size(), w.bodies.size());
  for (std::size_t i = 0; i < w.bodies.size(); ++i) {
    EXPECT_EQ(reader.records()[i].topic, w.topics[i]);
    EXPECT_EQ(reader.read(i), w.bodies[i]) << "record " << i;
  }
  // Frame counter and simulated time come from the bodies; wall time as given.
  EXPECT_EQ(reader.records()[3].frame, 12u);
  EXPECT_DOUBLE_EQ(reader.records()[3].sim_time, 0.02);
  EXPECT_DOUBLE_EQ(reader.records()[3].wall_time, 0.2);
}

INSTANTIATE_TEST_SUITE_P(StoredAndZstd, RecordingFormat, ::testing::Values(0, 3));

TEST(RecordingFormatTest, ZstdShrinksCompressibleBodies) {
  const fs::path plain = temp_file("plain.sphrec"), packed = temp_file("packed.sphrec");
  const std::string body = state_body(1, 0, 0) + std::string(20000, 'a');
  for (const auto& [path, level] : {std::pair{plain, 0}, std::pair{packed, 3}}) {
    RecordingWriter w(path, WriterOptions{.zstd_level = level});
    ASSERT_EQ(w.append("other/topic", body, 0), AppendStatus::ok);
  }
  EXPECT_LT(fs::file_size(packed), fs::file_size(plain) / 10);
  const RecordingReader r(packed);
  EXPECT_EQ(r.records()[0].topic, "other/topic");  // topic code 0: read from the header
  EXPECT_EQ(r.read(0), body);
}

TEST(RecordingFormatTest, CutAnywhereInTheLastRecordKeepsTheWholeOnes) {
  const fs::path path = temp_file("full.sphrec");
  const Written w = write_sample(path, {}, 3);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const RecordingReader full(path);
  const std::uint64_t last_start = full.records().back().offset;
  const std::uint64_t index_start = last_start + kRecordHeaderSize +
                                    std::string(net::kTopicParticlesSpeed).size() +
                                    w.bodies.back().size();
  // Every cut inside the last message record, and every cut inside the index and trailer.
  const fs::path cut = temp_file("cut.sphrec");
  for (std::uint64_t end = last_start; end < bytes.size(); end += (end < index_start ? 97 : 1)) {
    {
      std::ofstream out(cut, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(end));
    }
    const RecordingReader r(cut);
    EXPECT_FALSE(r.complete()) << "cut at " << end;
    const std::size_t whole = end >= index_start ? w.bodies.size() : w.bodies.size() - 1;
    ASSERT_EQ(r.records().size(), whole) << "cut at " << end;
    for (std::size_t i = 0; i < whole; ++i) EXPECT_EQ(r.read(i), w.bodies[i]);
  }
}

TEST(RecordingFormatTest, ForeignAndEmptyFilesAreRefusedWithAMessage) {
  const fs::path foreign = temp_file("foreign.bin");
  {
    std::ofstream out(foreign, std::ios::binary);
    out << "PK\x03\x04 this is a zip file, not a recording";
  }
  try {
    RecordingReader r(foreign);
    ADD_FAILURE() << "a foreign file was accepted";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("is not an sph recording"), std::string::npos) << e.what();
  }
  const fs::path header_only = temp_file("header_only.sphrec");
  { RecordingWriter w(header_only, {}); }  // closed with an empty index
  std::string bytes;
  {
    std::ifstream in(header_only, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  {
    std::ofstream out(header_only, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), 20);  // cut inside the file header
  }
  try {
    RecordingReader r(header_only);
    ADD_FAILURE() << "a file cut inside its header was accepted";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("inside its header"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RecordingReader(temp_file("does_not_exist.sphrec")), RecordingError);
}

TEST(RecordingFormatTest, DamagedBodyIsReportedNotReturned) {
  const fs::path path = temp_file("damaged.sphrec");
  write_sample(path, {}, 3);
  const std::uint64_t at = RecordingReader(path).records()[2].offset + kRecordHeaderSize + 40;
  {
    std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(static_cast<std::streamoff>(at));
    f.put('\x5a');
  }
  const RecordingReader r(path);
  EXPECT_NO_THROW(r.read(1));
  try {
    r.read(2);
    ADD_FAILURE() << "a damaged body was returned";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
}

TEST(RecordingFormatTest, SizeLimitEndsTheFileCompleteBelowTheLimit) {
  const fs::path path = temp_file("limited.sphrec");
  const std::uint64_t limit = 20000;
  RecordingWriter w(path, WriterOptions{.size_limit = limit});
  int ok = 0;
  AppendStatus status = AppendStatus::ok;
  for (int i = 0; i < 100 && status == AppendStatus::ok; ++i) {
    status = w.append(net::kTopicParticlesSpeed, frame_body(i, i * 0.01, 200, i), i * 0.1);
    ok += status == AppendStatus::ok;
  }
  EXPECT_EQ(status, AppendStatus::size_limit);
  EXPECT_NE(w.error().find("size limit"), std::string::npos);
  EXPECT_GT(ok, 0);
  EXPECT_LE(fs::file_size(path), limit);
  const RecordingReader r(path);
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(r.records().size(), static_cast<std::size_t>(ok));
}

TEST(RecordingFormatTest, UnwritablePathNamesThePathAndTheReason) {
  try {
    RecordingWriter w("/nonexistent-folder/run.sphrec", {});
    ADD_FAILURE() << "created a file in a missing folder";
  } catch (const RecordingError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("/nonexistent-folder/run.sphrec"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
}

TEST(RecordingFormatTest, FullDiskIsAClearError) {
  // /dev/full answers every write with ENOSPC, as a full disk does.
  try {
    RecordingWriter w("/dev/full", {});
    ADD_FAILURE() << "the header write to /dev/full succeeded";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("disk full"), std::string::npos) << e.what();
  }
}

TEST(RecorderTest, WritesOnItsThreadAndReportsTheSizeLimit) {
  const fs::path path = temp_file("recorder.sphrec");
  std::vector<std::string> log;
  std::mutex log_mutex;
  RecorderOptions o;
  o.path = path;
  o.writer.size_limit = 30000;
  o.max_queue = 1000;
  o.log = [&](const std::string& line) {
    std::lock_guard lock(log_mutex);
    log.push_back(line);
  };
  Recorder recorder(o);
  EXPECT_TRUE(recorder.wants(net::kTopicParticlesSpeed));
  EXPECT_TRUE(recorder.wants(net::kTopicState));
  EXPECT_FALSE(recorder.wants(net::kTopicMesh));
  EXPECT_FALSE(recorder.wants(net::kTopicParticles));
  for (int i = 0; i < 40; ++i) {
    zmq::message_t body(frame_body(i, i * 0.01, 200, i));
    recorder.push(net::kTopicParticlesSpeed, body);
  }
  recorder.stop();
  const RecorderStats stats = recorder.stats();
  EXPECT_FALSE(stats.active);
  EXPECT_NE(stats.error.find("size limit"), std::string::npos);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_NE(log[0].find("ended: size limit"), std::string::npos) << log[0];
  EXPECT_FALSE(recorder.wants(net::kTopicParticlesSpeed));  // the recording has ended
  const RecordingReader r(path);
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(r.records().size(), stats.records);
  EXPECT_GT(stats.records, 0u);
}

}  // namespace
}  // namespace sph::rec
