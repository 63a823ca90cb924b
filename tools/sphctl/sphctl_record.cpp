#include "sphctl_record.h"

#include <csignal>
#include <iostream>

#include "topics.h"

namespace sphctl {

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

int record(zmq::context_t& ctx, const std::string& pub, const std::string& cmd, double timeout_s,
           const RecordOptions& options, const sph::net::ClientSecurity& security) {
  using Clock = std::chrono::steady_clock;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  // The raw bytes are written as they came: a plain SUB socket, not the decoding Subscriber.
  zmq::socket_t sub(ctx, zmq::socket_type::sub);
  sub.set(zmq::sockopt::linger, 0);
  sub.set(zmq::sockopt::rcvhwm, 64);
  security.configure(sub);
  sub.connect(pub);
  sub.set(zmq::sockopt::subscribe, sph::net::kTopicState);
  sub.set(zmq::sockopt::subscribe, sph::net::kTopicParticlesSpeed);
  if (options.mesh) sub.set(zmq::sockopt::subscribe, sph::net::kTopicMesh);

  std::unique_ptr<sph::rec::RecordingWriter> writer;
  try {
    writer = std::make_unique<sph::rec::RecordingWriter>(options.file, options.writer);
  } catch (const sph::rec::RecordingError& e) {
    std::cerr << "sphctl: record: " << e.what() << "\n";
    return 1;
  }
  const auto start = Clock::now();
  const auto since_start = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };

  // The clone pattern (common/client.h): subscribed to "state" first, then ask for it.
  const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  sph::net::CommandClient client(ctx, cmd, timeout, security);
  const sph::net::CommandResult got = client.get_state();
  if (got.status == sph::net::CommandStatus::no_server)
    std::cerr << "sphctl: record: no state from " << cmd
              << " (recording the published state changes only)\n";
  else
    writer->append(sph::net::kTopicState, got.state.SerializeAsString(), since_start());

  std::uint64_t frames = 0, meshes = 0;
  auto last_heard = Clock::now();
  int code = 0;
  while (!g_stop) {
    if (options.seconds > 0 && since_start() >= options.seconds) break;
    zmq::pollitem_t item{sub.handle(), 0, ZMQ_POLLIN, 0};
    zmq::poll(&item, 1, std::chrono::milliseconds(100));
    if (!(item.revents & ZMQ_POLLIN)) {
      if (Clock::now() - last_heard > timeout) {
        std::cerr << "sphctl: record: nothing published on " << pub << " for " << timeout_s
                  << " s (is a server running there?)\n";
        code = 3;
        break;
      }
      continue;
    }
    zmq::message_t topic, body;
    if (!sub.recv(topic, zmq::recv_flags::dontwait)) continue;
    if (!topic.more() || !sub.recv(body, zmq::recv_flags::dontwait) || body.more()) continue;
    last_heard = Clock::now();
    const auto status = writer->append(topic.to_string_view(), body.to_string_view(), since_start());
    if (status == sph::rec::AppendStatus::size_limit) {
      std::cerr << "sphctl: record: " << writer->error() << "; recording ended\n";
      break;
    }
    if (status == sph::rec::AppendStatus::failed) {
      std::cerr << "sphctl: record: " << writer->error() << "\n";
      code = 1;
      break;
    }
    if (topic.to_string_view() == sph::net::kTopicMesh)
      ++meshes;
    else if (topic.to_string_view() != sph::net::kTopicState)
      ++frames;
  }
  writer->close();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  std::cout << "recorded " << frames << " particle frames, " << meshes << " meshes, "
            << writer->records() << " records, " << writer->bytes_written() << " bytes to "
            << options.file << " in " << since_start() << " s" << std::endl;
  return code;
}

}  // namespace sphctl
