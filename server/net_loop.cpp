#include "net_loop.h"

#include <array>
#include <iterator>
#include <zmq_addon.hpp>

#include "reply.h"
#include "sph.pb.h"
#include "thread_messages.h"
#include "topics.h"

namespace sph::server {

namespace tm = thread_msg;

NetLoop::NetLoop(zmq::socket_t router, zmq::socket_t xpub, zmq::socket_t pair,
                 zmq::socket_t mesh_pair, const ServerConfig& config,
                 const net::ServerSecurity* security)
    : router_(std::move(router)),
      xpub_(std::move(xpub)),
      pair_(std::move(pair)),
      mesh_pair_(std::move(mesh_pair)),
      config_(config),
      security_(security) {}

void NetLoop::run(const std::atomic<bool>& stop) {
  std::array<zmq::pollitem_t, 4> items{{{router_.handle(), 0, ZMQ_POLLIN, 0},
                                        {xpub_.handle(), 0, ZMQ_POLLIN, 0},
                                        {pair_.handle(), 0, ZMQ_POLLIN, 0},
                                        {mesh_pair_.handle(), 0, ZMQ_POLLIN, 0}}};
  send_wants();  // a recording wants frames before any subscriber comes
  while (!stop.load(std::memory_order_relaxed)) {
    // A short timeout so that a stop request is seen within a tenth of a second.
    zmq::poll(items.data(), items.size(), std::chrono::milliseconds(100));
    if (items[2].revents & ZMQ_POLLIN) on_simulation();
    if (items[3].revents & ZMQ_POLLIN) on_mesh_worker();
    if (items[1].revents & ZMQ_POLLIN) on_subscription();
    if (items[0].revents & ZMQ_POLLIN) on_command();
  }
}

void NetLoop::on_command() {
  for (int burst = 0; burst < 64; ++burst) {
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(router_, std::back_inserter(parts), zmq::recv_flags::dontwait)) return;
    if (parts.size() < 2) continue;  // no body at all: nothing to answer
    // [identity][...envelope...][body]: a DEALER sends [body], a REQ socket [empty][body]; the
    // reply goes back with the same envelope.
    zmq::message_t body = std::move(parts.back());
    parts.pop_back();
    v1::Command command;
    if (!command.ParseFromArray(body.data(), static_cast<int>(body.size()))) {
      reply_now(std::move(parts), 0, v1::MALFORMED,
                "the " + std::to_string(body.size()) + " bytes received do not parse as a Command");
      continue;
    }
    // A client whose CURVE key is on the watch list only may ask for the state, nothing else.
    const bool may_steer = security_ == nullptr || security_->may_steer(body);
    if (!may_steer && command.kind_case() != v1::Command::kGetState) {
      reply_now(std::move(parts), command.request_id(), v1::NOT_ALLOWED,
                "not allowed to steer: this client's key may only watch (it is not on the "
                "server's --allow-steer list)",
                /*may_steer=*/false);
      continue;
    }
    if (command.has_get_state() && command.protocol_version() == net::kProtocolVersion &&
        !last_state_.empty()) {
      // Answered here from the latest snapshot: frame and time as of the last finished step.
      v1::Reply reply = make_reply(command.request_id());
      reply.mutable_state()->ParseFromString(last_state_);
      if (!may_steer) reply.mutable_state()->set_may_steer(false);
      parts.emplace_back(reply.SerializeAsString());
      zmq::send_multipart(router_, parts, zmq::send_flags::dontwait);
      continue;
    }
    if (static_cast<int>(pending_.size()) >= config_.max_pending_commands) {
      reply_now(std::move(parts), command.request_id(), v1::RESOURCE_LIMIT,
                "server busy: " + std::to_string(pending_.size()) +
                    " commands are waiting for the simulation; try again");
      continue;
    }
    const std::uint64_t ticket = next_ticket_++;
    if (!may_steer) watch_only_tickets_.insert(ticket);
    pending_.emplace(ticket, std::move(parts));
    tm::send(pair_, tm::kCommand, tm::pack_u64(ticket), std::move(body));
  }
}

void NetLoop::reply_now(std::vector<zmq::message_t> envelope, std::uint64_t request_id,
                        v1::ErrorCode code, const std::string& error, bool may_steer) {
  v1::Reply reply = make_reply(request_id, ReplyError{code, error});
  if (!last_state_.empty()) reply.mutable_state()->ParseFromString(last_state_);
  if (!may_steer) reply.mutable_state()->set_may_steer(false);
  envelope.emplace_back(reply.SerializeAsString());
  // ROUTER drops what it cannot deliver; never block on a client.
  zmq::send_multipart(router_, envelope, zmq::send_flags::dontwait);
}

void NetLoop::on_subscription() {
  for (int burst = 0; burst < 256; ++burst) {
    zmq::message_t event;
    if (!xpub_.recv(event, zmq::recv_flags::dontwait)) break;
    // Subscription events are one byte (1 subscribe, 0 unsubscribe) then the topic. The XPUB
    // reports every subscribe (xpub_verbose) but only a topic's last unsubscribe, so a set
    // suffices.
    if (event.size() < 1) continue;
    const auto* bytes = static_cast<const char*>(event.data());
    std::string topic(bytes + 1, event.size() - 1);
    if (bytes[0] == 1) {
      // The state is published on changes only: a client subscribing to it gets the last one now
      // (the others that get it take it as the latest again), not at the next change, which may
      // never come (ServerCommands.ALateStateSubscriberGetsTheStateAtOnce).
      if (!last_state_.empty() && net::kTopicState.starts_with(topic)) {
        std::array<zmq::message_t, 2> out{zmq::message_t(net::kTopicState),
                                          zmq::message_t(last_state_)};
        zmq::send_multipart(xpub_, out, zmq::send_flags::dontwait);
      }
      subscriptions_.insert(std::move(topic));
    } else if (bytes[0] == 0) {
      subscriptions_.erase(topic);
    }
  }
  send_wants();
}

std::uint32_t wants_from(const std::set<std::string>& subscriptions) {
  // ZeroMQ matches by prefix: a subscription gets a topic when it is a prefix of it, so an empty
  // one gets every topic. Particle frames are cheap and are built for any subscription that gets
  // them; a mesh costs a surface reconstruction, so only a subscription that names the mesh topic
  // (a non-empty prefix of it) makes the server build meshes. An empty subscriber still receives
  // meshes that others asked for. Guarded by net_wants_test.
  const auto wanted = [&](std::string_view topic, bool empty_counts) {
    for (const std::string& s : subscriptions)
      if ((empty_counts || !s.empty()) && topic.starts_with(s)) return true;
    return false;
  };
  std::uint32_t wants = 0;
  if (wanted(net::kTopicParticles, true)) wants |= tm::kWantPlain;
  if (wanted(net::kTopicParticlesSpeed, true)) wants |= tm::kWantSpeed;
  if (wanted(net::kTopicMesh, false)) wants |= tm::kWantMesh;
  // Compact forms cost an encoding each: like meshes, only a subscription naming them asks.
  for (bool speed : {false, true})
    for (std::size_t j = 0; j < net::kCompactDividers.size(); ++j)
      if (wanted(net::compact_topic(speed, net::kCompactDividers[j]), false))
        wants |= tm::want_compact(speed, j);
  if (wanted(net::kTopicCompactMesh, false)) wants |= tm::kWantCompactMesh;
  return wants;
}

void NetLoop::send_wants() {
  std::uint32_t wants = wants_from(subscriptions_);
  if (recorder_) {
    wants |= tm::kWantSpeed;
    if (recorder_->wants_mesh()) wants |= tm::kWantMesh;
  }
  if (wants == wants_) return;
  wants_ = wants;
  tm::send(pair_, tm::kWants, tm::pack_u32(wants));
}

void NetLoop::forward(zmq::message_t& topic, zmq::message_t& body) {
  if (recorder_ && recorder_->wants(topic.to_string_view()))
    recorder_->push(topic.to_string_view(), body);
  if (recorder_ && !recorder_->wants(net::kTopicState)) {
    // The recording has ended (size limit or a failed write): frames only for subscribers.
    recorder_ = nullptr;
    send_wants();
  }
  // XPUB drops messages for a subscriber whose queue is full (its high-water mark): a slow
  // viewer loses frames and slows nobody.
  std::array<zmq::message_t, 2> out{std::move(topic), std::move(body)};
  zmq::send_multipart(xpub_, out, zmq::send_flags::dontwait);
}

void NetLoop::on_mesh_worker() {
  for (int burst = 0; burst < 16; ++burst) {
    // What the simulation thread sent before the worker sent this (a new generation above all)
    // is taken first, so that a mesh of an old scene is never forwarded after the new State.
    on_simulation();
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(mesh_pair_, std::back_inserter(parts), zmq::recv_flags::dontwait))
      return;
    std::uint64_t generation = 0;
    if (parts.size() != 4 || parts[0].to_string_view() != tm::kWorkerPublish ||
        !tm::unpack_u64(parts[1], generation))
      continue;
    if (generation < generation_) continue;  // built from particles of an earlier scene
    forward(parts[2], parts[3]);
  }
}

void NetLoop::on_simulation() {
  for (int burst = 0; burst < 256; ++burst) {
    std::vector<zmq::message_t> parts;
    if (!zmq::recv_multipart(pair_, std::back_inserter(parts), zmq::recv_flags::dontwait)) return;
    const std::string_view tag = parts[0].to_string_view();
    if (tag == tm::kSnapshot && parts.size() == 2) {
      last_state_ = parts[1].to_string();
      continue;
    }
    if (tag == tm::kGeneration && parts.size() == 2) {
      tm::unpack_u64(parts[1], generation_);
      continue;
    }
    if (parts.size() != 3) continue;
    if (tag == tm::kPublish) {
      if (parts[1].to_string_view() == net::kTopicState) last_state_ = parts[2].to_string();
      forward(parts[1], parts[2]);
    } else if (tag == tm::kReply) {
      std::uint64_t ticket = 0;
      if (!tm::unpack_u64(parts[1], ticket)) continue;
      auto it = pending_.find(ticket);
      if (it == pending_.end()) continue;
      std::vector<zmq::message_t> out = std::move(it->second);
      pending_.erase(it);
      if (watch_only_tickets_.erase(ticket)) {
        // The simulation thread does not know the client: mark its state read-only here.
        v1::Reply reply;
        if (reply.ParseFromArray(parts[2].data(), static_cast<int>(parts[2].size()))) {
          reply.mutable_state()->set_may_steer(false);
          parts[2] = zmq::message_t(reply.SerializeAsString());
        }
      }
      out.push_back(std::move(parts[2]));
      zmq::send_multipart(router_, out, zmq::send_flags::dontwait);
    }
  }
}

}  // namespace sph::server
