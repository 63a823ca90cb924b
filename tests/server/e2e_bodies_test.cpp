// Solid bodies over real sockets (proto/sph.proto: BodyShape in the State, BodyPose in every
// frame, AddBody / RemoveBody / MoveBody): round trips, poses that move at a kinematic body's
// velocity in plain and compact frames, the scene's bodies and a mesh's triangles, and every bad
// input refused with its message while the server keeps stepping.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <thread>

#include "commands.h"
#include "e2e_util.h"

namespace sph::test {
namespace {

using net::commands::BodyMotion;

const v1::BodyShape* find_body(const v1::State& s, std::uint32_t id) {
  for (const auto& b : s.bodies())
    if (b.id() == id) return &b;
  return nullptr;
}

const v1::BodyPose* find_pose(const v1::ParticleFrame& f, std::uint32_t id) {
  for (const auto& p : f.bodies())
    if (p.id() == id) return &p;
  return nullptr;
}

v1::Body sphere(double radius, std::array<double, 3> at, const char* kind = "kinematic") {
  v1::Body b;
  b.set_shape("sphere");
  b.set_kind(kind);
  b.set_radius(radius);
  for (double v : at) b.add_position(v);
  return b;
}

std::string scene_file(const char* name) {
  return std::string(SPH_SCENES_DIR) + "/" + name;
}

TEST(ServerBodies, AddListMoveRemoveRoundTrip) {
  ServerProcess server(kServerBin, small_server());
  zmq::context_t ctx;
  net::Subscriber sub(ctx, server.pub());
  sub.subscribe(net::kTopicState);
  sub.subscribe(net::kTopicParticles);
  ASSERT_TRUE(wait_for_frame(sub));  // connected and subscribed
  net::CommandClient client(ctx, server.cmd());
  const auto before = client.get_state();
  ASSERT_TRUE(before.ok());
  EXPECT_EQ(before.state.bodies_size(), 0) << "the built-in dam break has no bodies";

  v1::Body box;
  box.set_shape("box");
  box.set_kind("kinematic");
  for (double v : {0.05, 0.04, 0.03}) box.add_half_extents(v);
  for (double v : {0.1, 0.3, -0.1}) box.add_position(v);
  box.set_density(700);
  const auto added = client.add_body(box);
  ASSERT_TRUE(added.ok()) << added.error;
  const std::uint32_t id = added.body_id;
  EXPECT_GT(id, 0u);
  EXPECT_GT(added.state.revision(), before.state.revision());
  const v1::BodyShape* shape = find_body(added.state, id);
  ASSERT_NE(shape, nullptr);
  EXPECT_EQ(shape->shape(), "box");
  EXPECT_EQ(shape->kind(), "kinematic");
  ASSERT_EQ(shape->half_extents_size(), 3);
  EXPECT_FLOAT_EQ(shape->half_extents(1), 0.04f);
  EXPECT_FLOAT_EQ(shape->density(), 700);
  EXPECT_FLOAT_EQ(shape->scale(), 1);
  ASSERT_EQ(shape->pose().position_size(), 3);
  EXPECT_FLOAT_EQ(shape->pose().position(1), 0.3f);
  // Every subscriber hears of it on the state topic.
  EXPECT_TRUE(wait_for(sub, [&](const net::Published& m) {
    return m.state() && m.state()->revision() == added.state.revision() &&
           find_body(*m.state(), id) != nullptr;
  }));

  // A second body gets another id; both are listed.
  const auto second = client.add_body(sphere(0.04, {-0.2, 0.3, 0.1}));
  ASSERT_TRUE(second.ok()) << second.error;
  EXPECT_NE(second.body_id, id);
  EXPECT_EQ(second.state.bodies_size(), 2);

  // Move: pose and velocity, each optional. Paused, so the pose stays where it was put.
  const auto paused = client.pause();
  ASSERT_TRUE(paused.ok());
  BodyMotion to;
  to.position = {0.0, 0.25, 0.05};
  to.orientation = {0.0, 0.0, 2.0, 0.0};  // normalised by the server: a half turn about y
  const auto moved = client.send(net::commands::move_body(id, to));
  ASSERT_TRUE(moved.ok()) << moved.error;
  EXPECT_EQ(moved.state.revision(), paused.state.revision()) << "a move is no new revision";
  auto state = client.get_state();  // answered from the snapshot the move refreshed
  ASSERT_NE(find_body(state.state, id), nullptr);
  const v1::BodyPose& pose = find_body(state.state, id)->pose();
  EXPECT_FLOAT_EQ(pose.position(1), 0.25f);
  EXPECT_FLOAT_EQ(pose.position(2), 0.05f);
  ASSERT_EQ(pose.orientation_size(), 4);
  EXPECT_NEAR(std::abs(pose.orientation(2)), 1.0f, 1e-6f);
  BodyMotion spin;
  spin.angular_velocity = {0.0, 1.5, 0.0};
  ASSERT_TRUE(client.send(net::commands::move_body(id, spin)).ok());
  state = client.get_state();
  ASSERT_NE(find_body(state.state, id), nullptr);
  const v1::BodyPose& spun = find_body(state.state, id)->pose();
  EXPECT_FLOAT_EQ(spun.angular_velocity(1), 1.5f);
  EXPECT_FLOAT_EQ(spun.position(1), 0.25f) << "a velocity alone keeps the pose";

  const auto removed = client.remove_body(id);
  ASSERT_TRUE(removed.ok()) << removed.error;
  EXPECT_EQ(find_body(removed.state, id), nullptr);
  EXPECT_EQ(removed.state.bodies_size(), 1);
  // Frames no longer carry it.
  net::Subscriber frames(ctx, server.pub());
  frames.subscribe(net::kTopicParticles);
  EXPECT_TRUE(wait_for(frames, [&](const net::Published& m) {
    return m.particles() && m.particles()->revision() == removed.state.revision() &&
           m.particles()->bodies_size() == 1 && !find_pose(*m.particles(), id);
  }));
}

// The frames' statistics of the bodies (StepStats: fluid_inside_bodies, body_corrections,
// body_penetration_max; the viewer's HUD shows them): a sphere put into still water by a move
// has water inside it until the next step, which pushes that water out and says so.
TEST(ServerBodies, FramesCountTheWaterPutBackOutOfABodyAndNoneLeftInside) {
  ServerProcess server(kServerBin,
                       small_server({"--paused", "--scene", scene_file("still_water.json"), "--set",
                                     "particle_count=2000"}));
  zmq::context_t ctx;
  net::Subscriber sub(ctx, server.pub());
  sub.subscribe(net::kTopicParticles);
  ASSERT_TRUE(wait_for_frame(sub));
  net::CommandClient client(ctx, server.cmd());
  const auto added = client.add_body(sphere(0.06, {0.0, 0.3, 0.0}));  // above the water
  ASSERT_TRUE(added.ok()) << added.error;
  ASSERT_TRUE(client.step(1).ok());
  const auto dry = wait_for(sub, [&](const net::Published& m) {
    return m.particles() && m.particles()->frame() >= 1 && m.particles()->bodies_size() == 1;
  });
  ASSERT_TRUE(dry);
  EXPECT_EQ(dry->particles()->stats().body_corrections(), 0u) << "no water near it yet";
  EXPECT_EQ(dry->particles()->stats().fluid_inside_bodies(), 0u);

  BodyMotion into;
  into.position = {0.0, -0.2, 0.0};  // 0.3 m under the surface
  ASSERT_TRUE(client.send(net::commands::move_body(added.body_id, into)).ok());
  const std::uint64_t frame = dry->particles()->frame();
  ASSERT_TRUE(client.step(1).ok());
  const auto wet = wait_for(sub, [&](const net::Published& m) {
    return m.particles() && m.particles()->frame() > frame;
  });
  ASSERT_TRUE(wet);
  const v1::StepStats& st = wet->particles()->stats();
  // The sphere holds 4/3 pi r^3 / d^3 of the fluid's lattice points: about 19 at d = 0.036 m.
  EXPECT_GT(st.body_corrections(), 5u);
  EXPECT_GT(st.body_penetration_max(), 0.0);
  EXPECT_LE(st.body_penetration_max(), 0.06) << "no deeper than the sphere's radius";
  EXPECT_EQ(st.fluid_inside_bodies(), 0u);
}

TEST(ServerBodies, AKinematicBodysPoseMovesAtItsVelocityInPlainAndCompactFrames) {
  // Paused and stepped by command, so the body stays in the box however fast the machine steps.
  ServerProcess server(kServerBin, small_server({"--paused"}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  v1::Body b = sphere(0.05, {-0.3, 0.3, 0.0});
  for (double v : {0.2, 0.0, -0.1}) b.add_velocity(v);
  const auto added = client.add_body(b);
  ASSERT_TRUE(added.ok()) << added.error;
  for (const std::string topic :
       {std::string(net::kTopicParticles), net::compact_topic(false, 1)}) {
    net::Subscriber sub(ctx, server.pub());
    sub.subscribe(topic);
    const auto ours = [&](const net::Published& m) {
      return m.particles() && find_pose(*m.particles(), added.body_id);
    };
    const auto first = wait_for(sub, ours);
    ASSERT_TRUE(first) << topic << ": no frame with the body";
    const std::uint64_t frame0 = first->particles()->frame();
    ASSERT_TRUE(client.step(10).ok());
    const auto later = wait_for(sub, [&](const net::Published& m) {
      return ours(m) && m.particles()->frame() == frame0 + 10;
    });
    ASSERT_TRUE(later) << topic << ": no frame after the steps";
    const v1::BodyPose& p0 = *find_pose(*first->particles(), added.body_id);
    const v1::BodyPose& p1 = *find_pose(*later->particles(), added.body_id);
    const double dt = later->particles()->sim_time() - first->particles()->sim_time();
    ASSERT_GT(dt, 0);
    EXPECT_NEAR(p1.position(0) - p0.position(0), 0.2 * dt, 1e-5) << topic;
    EXPECT_NEAR(p1.position(1) - p0.position(1), 0.0, 1e-5) << topic;
    EXPECT_NEAR(p1.position(2) - p0.position(2), -0.1 * dt, 1e-5) << topic;
    EXPECT_FLOAT_EQ(p1.velocity(0), 0.2f) << topic;
    EXPECT_EQ(later->compact, topic != net::kTopicParticles);
  }
}

TEST(ServerBodies, TheScenesBodiesAndAMeshsTrianglesAreInTheState) {
  ServerProcess server(kServerBin,
                       small_server({"--scene", scene_file("dam_break_mesh_obstacle.json"), "--set",
                                     "particle_count=500"}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  const auto r = client.get_state();
  ASSERT_TRUE(r.ok()) << r.error;
  ASSERT_EQ(r.state.bodies_size(), 1);
  const v1::BodyShape& torus = r.state.bodies(0);
  EXPECT_EQ(torus.id(), 1u) << "scene bodies are 1..n in scene order";
  EXPECT_EQ(torus.shape(), "mesh");
  EXPECT_EQ(torus.kind(), "static");
  EXPECT_EQ(torus.mesh_name(), "torus.stl") << "the file's name, not the server's folders";
  EXPECT_EQ(torus.triangle_count(), 256u);
  ASSERT_EQ(torus.vertices().size(), torus.vertex_count() * 12u);
  ASSERT_EQ(torus.indices().size(), torus.triangle_count() * 12u);
  std::vector<std::uint32_t> indices(3 * torus.triangle_count());
  std::memcpy(indices.data(), torus.indices().data(), torus.indices().size());
  for (std::uint32_t i : indices) ASSERT_LT(i, torus.vertex_count());
  // The scene's pose: raised to y = -0.3, turned 20 degrees about z.
  EXPECT_FLOAT_EQ(torus.pose().position(1), -0.3f);
  EXPECT_NEAR(torus.pose().orientation(0), std::cos(10.0 * M_PI / 180.0), 1e-6);
  EXPECT_NEAR(torus.pose().orientation(3), std::sin(10.0 * M_PI / 180.0), 1e-6);

  // A mesh body added over the network, from the server's scene folder.
  v1::Body mesh;
  mesh.set_shape("mesh");
  mesh.set_kind("kinematic");
  mesh.set_mesh("meshes/torus.stl");
  mesh.set_scale(0.5);
  for (double v : {-0.2, 0.3, 0.0}) mesh.add_position(v);
  const auto added = client.add_body(mesh);
  ASSERT_TRUE(added.ok()) << added.error;
  EXPECT_EQ(added.body_id, 2u);
  const v1::BodyShape* copy = find_body(added.state, 2);
  ASSERT_NE(copy, nullptr);
  EXPECT_EQ(copy->vertices(), torus.vertices());
  EXPECT_FLOAT_EQ(copy->scale(), 0.5f);
}

TEST(ServerBodies, EveryBadBodyInputGetsItsErrorAndSteppingContinues) {
  ServerProcess server(kServerBin, small_server({"--scene", scene_file("dam_break_obstacle.json"),
                                                 "--set", "particle_count=500"}));
  zmq::context_t ctx;
  net::CommandClient client(ctx, server.cmd());
  const auto ok = client.add_body(sphere(0.05, {-0.3, 0.3, 0.0}));
  ASSERT_TRUE(ok.ok()) << ok.error;
  const std::uint32_t id = ok.body_id;
  const auto before = client.get_state();
  ASSERT_TRUE(before.ok());
  const auto expect_error = [&](const net::CommandResult& r, v1::ErrorCode code,
                                const std::string& mentions) {
    EXPECT_EQ(r.status, net::CommandStatus::server_error) << mentions;
    EXPECT_EQ(r.code, code) << mentions << ": " << r.error;
    EXPECT_NE(r.error.find(mentions), std::string::npos) << r.error;
    EXPECT_EQ(r.state.revision(), before.state.revision()) << "something changed: " << mentions;
    ASSERT_EQ(r.state.bodies_size(), before.state.bodies_size()) << mentions;
    // The reply's state is made after the command: every body where it was.
    for (int i = 0; i < r.state.bodies_size(); ++i)
      for (int k = 0; k < 3; ++k)
        EXPECT_FLOAT_EQ(r.state.bodies(i).pose().position(k),
                        before.state.bodies(i).pose().position(k))
            << mentions << ": body " << r.state.bodies(i).id() << " moved";
  };
  const auto add = [&](v1::Body b) { return client.add_body(std::move(b)); };

  // Bad descriptions: BAD_SCENE, the field named.
  expect_error(client.send([] {
    v1::Command c;
    c.mutable_add_body();
    return c;
  }()),
               v1::BAD_SCENE, "no body given");
  v1::Body b = sphere(0.05, {0, 0.3, 0});
  b.set_shape("cone");
  expect_error(add(b), v1::BAD_SCENE, "unknown shape 'cone'");
  b = sphere(0.05, {0, 0.3, 0});
  b.set_kind("floating");
  expect_error(add(b), v1::BAD_SCENE, "unknown kind 'floating'");
  expect_error(add(sphere(0, {0, 0.3, 0})), v1::BAD_SCENE, "add_body.body.radius");
  expect_error(add(sphere(std::nan(""), {0, 0.3, 0})), v1::BAD_SCENE, "add_body.body.radius");
  b = sphere(0.05, {0, 0.3, 0});
  b.set_density(0);
  expect_error(add(b), v1::BAD_SCENE, "add_body.body.density");
  b = sphere(0.05, {0, 0.3, 0});
  b.set_density(std::nan(""));
  expect_error(add(b), v1::BAD_SCENE, "add_body.body.density");
  b = sphere(0.05, {0, 0.3, 0});
  b.add_half_extents(0.1);
  expect_error(add(b), v1::BAD_SCENE, "a sphere has no half_extents");
  b = sphere(0.05, {0, 0.3, 0});
  b.mutable_position()->RemoveLast();
  expect_error(add(b), v1::BAD_SCENE, "add_body.body.position");
  expect_error(add(sphere(0.1, {0.45, 0.0, 0.0})), v1::BAD_SCENE, "outside the box");
  // A mesh only from the server's scene folder, whether or not the file is there.
  for (const char* path : {"/etc/hostname", "../scenes/meshes/torus.stl", "meshes/../../x.stl"}) {
    b = v1::Body();
    b.set_shape("mesh");
    b.set_mesh(path);
    expect_error(add(b), v1::BAD_SCENE, "inside its scene folder");
  }
  b = v1::Body();
  b.set_shape("mesh");
  b.set_mesh("meshes/no_such_mesh.stl");
  expect_error(add(b), v1::BAD_SCENE, "add_body.body.mesh");

  // Unknown ids and bad values: BAD_PARAMETER.
  BodyMotion at;
  at.position = {0.0, 0.2, 0.0};
  expect_error(client.remove_body(id + 100), v1::BAD_PARAMETER,
               "no body with id " + std::to_string(id + 100));
  expect_error(client.send(net::commands::move_body(id + 100, at)), v1::BAD_PARAMETER,
               "no body with id " + std::to_string(id + 100));
  expect_error(client.send(net::commands::move_body(id, BodyMotion{})), v1::BAD_PARAMETER,
               "nothing to do");
  BodyMotion bad;
  bad.position = {0.0, std::nan(""), 0.0};
  expect_error(client.send(net::commands::move_body(id, bad)), v1::BAD_PARAMETER,
               "move_body.position: not a finite number");
  bad = BodyMotion{};
  bad.velocity = {std::numeric_limits<double>::infinity(), 0.0, 0.0};
  expect_error(client.send(net::commands::move_body(id, bad)), v1::BAD_PARAMETER,
               "move_body.velocity");
  bad = BodyMotion{};
  bad.orientation = {0.0, 0.0, 0.0, 0.0};
  expect_error(client.send(net::commands::move_body(id, bad)), v1::BAD_PARAMETER,
               "move_body.orientation");
  v1::Command short_vector = net::commands::move_body(id, BodyMotion{});
  short_vector.mutable_move_body()->add_angular_velocity(1.0);
  expect_error(client.send(short_vector), v1::BAD_PARAMETER,
               "move_body.angular_velocity: expected 3 numbers, got 1");
  // The scene's box is static: it takes no velocity (body 1, scene order).
  BodyMotion push;
  push.velocity = {0.1, 0.0, 0.0};
  expect_error(client.send(net::commands::move_body(1, push)), v1::BAD_PARAMETER, "static");
  // All or nothing: a pose with a velocity the simulation refuses leaves the pose as it was.
  push.position = {0.1, -0.3, 0.0};
  expect_error(client.send(net::commands::move_body(1, push)), v1::BAD_PARAMETER, "static");

  // Nothing changed, and the simulation is still stepping.
  const auto after = client.get_state();
  ASSERT_TRUE(after.ok());
  EXPECT_EQ(after.state.revision(), before.state.revision());
  EXPECT_TRUE(keeps_stepping(ctx, server.pub())) << "the simulation stopped stepping";
}

}  // namespace
}  // namespace sph::test
