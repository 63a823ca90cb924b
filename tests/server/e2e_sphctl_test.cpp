// sphctl against a real server: output, JSON, exit codes.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "e2e_util.h"

namespace sph::test {
namespace {

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) out.push_back(line);
  return out;
}

class Sphctl : public ::testing::Test {
 protected:
  ProgramResult ctl(std::vector<std::string> args) {
    args.insert(args.begin(), {"--cmd", server.cmd(), "--pub", server.pub(), "--timeout", "5"});
    return run_program(kSphctlBin, args);
  }
  ServerProcess server{kServerBin, small_server()};
};

TEST_F(Sphctl, GetPrintsStateAndJson) {
  auto r = ctl({"get"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("viscosity"), std::string::npos);
  EXPECT_NE(r.out.find("revision"), std::string::npos);
  // Which pressure solver a parameter acts in (ParameterState.solvers); none named: every solver.
  const auto line_of = [&](const std::string& name) {
    for (const auto& line : lines(r.out))
      if (line.starts_with("  " + name + " ")) return line;
    ADD_FAILURE() << "no line for " << name << " in\n" << r.out;
    return std::string();
  };
  EXPECT_NE(line_of("stiffness").find("solver mueller2003 only"), std::string::npos) << r.out;
  EXPECT_NE(line_of("dfsph_density_tolerance").find("solver dfsph only"), std::string::npos);
  EXPECT_EQ(line_of("viscosity").find("solver"), std::string::npos) << r.out;
  r = ctl({"get", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.front(), '{');
  EXPECT_NE(r.out.find("\"revision\""), std::string::npos);
  EXPECT_NE(r.out.find("\"name\":\"viscosity\""), std::string::npos);
  EXPECT_NE(r.out.find("\"solvers\":[\"mueller2003\"]"), std::string::npos) << r.out;
}

TEST_F(Sphctl, SetAndItsExitCodes) {
  auto r = ctl({"set", "viscosity=3", "clamp_negative_pressure=off"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = ctl({"get", "--json"});
  EXPECT_NE(r.out.find("\"name\":\"viscosity\",\"value\":3"), std::string::npos) << r.out;
  r = ctl({"set", "viscosity=1000"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("out of range"), std::string::npos) << r.err;
  r = ctl({"set", "viscosity"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = ctl({"set", "viscosity=abc"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  r = ctl({"frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
}

TEST_F(Sphctl, SolverByNameAndItsBadValues) {
  auto r = ctl({"set", "solver=foo"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("solver=foo"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("mueller2003, dfsph"), std::string::npos) << r.err;
  for (const char* bad : {"dfsph_density_tolerance=0", "dfsph_density_tolerance=nan",
                          "dfsph_divergence_tolerance=0", "dfsph_max_iterations=0"}) {
    r = ctl({"set", bad});
    EXPECT_EQ(r.exit_code, 1) << bad << ": " << r.err;
    const std::string name = std::string(bad).substr(0, std::string(bad).find('='));
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
  }
  // The built-in scene runs DFSPH; the names switch it either way.
  r = ctl({"get", "--json"});
  EXPECT_NE(r.out.find("\"name\":\"solver\",\"value\":1"), std::string::npos) << r.out;
  r = ctl({"set", "solver=mueller2003"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = ctl({"get", "--json"});
  EXPECT_NE(r.out.find("\"name\":\"solver\",\"value\":0"), std::string::npos) << r.out;
  r = ctl({"set", "solver=dfsph"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = ctl({"get", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"name\":\"solver\",\"value\":1"), std::string::npos) << r.out;
}

TEST_F(Sphctl, PauseStepResumeRestart) {
  EXPECT_EQ(ctl({"step", "3"}).exit_code, 1);  // running: refused
  EXPECT_EQ(ctl({"pause"}).exit_code, 0);
  EXPECT_EQ(ctl({"step", "3"}).exit_code, 0);
  EXPECT_EQ(ctl({"resume"}).exit_code, 0);
  EXPECT_EQ(ctl({"restart"}).exit_code, 0);
}

TEST_F(Sphctl, WatchAsksForCompactFrames) {
  auto r = ctl({"watch", "--frames", "3", "--compact", "2", "--speed"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto out = lines(r.out);
  ASSERT_EQ(out.size(), 3u) << r.out;
  for (const auto& l : out) EXPECT_EQ(l.rfind("compact/speed/2 frame ", 0), 0u) << l;
  r = ctl({"watch", "--frames", "1", "--compact", "3"});
  EXPECT_NE(r.exit_code, 0) << "a divider the server does not publish is refused";
}

TEST_F(Sphctl, WatchPrintsFramesAndJson) {
  auto r = ctl({"watch", "--frames", "3"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  auto out = lines(r.out);
  ASSERT_EQ(out.size(), 3u) << r.out;
  for (const auto& l : out) EXPECT_EQ(l.rfind("particles/plain frame ", 0), 0u) << l;
  r = ctl({"watch", "--frames", "2", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  out = lines(r.out);
  ASSERT_EQ(out.size(), 2u);
  for (const auto& l : out) {
    EXPECT_EQ(l.rfind("{\"topic\":\"particles/plain\"", 0), 0u) << l;
    EXPECT_NE(l.find("\"particle_count\""), std::string::npos);
    EXPECT_EQ(l.back(), '}');
  }
}

TEST_F(Sphctl, WatchMeshPrintsVertexAndTriangleCounts) {
  auto r = ctl({"watch", "--mesh", "--frames", "2"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  auto out = lines(r.out);
  ASSERT_EQ(out.size(), 2u) << r.out;
  for (const auto& l : out) {
    EXPECT_EQ(l.rfind("mesh frame ", 0), 0u) << l;
    EXPECT_NE(l.find(" vertices "), std::string::npos);
    EXPECT_NE(l.find(" triangles "), std::string::npos);
  }
  r = ctl({"watch", "--mesh", "--frames", "1", "--json"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{\"topic\":\"mesh\"", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("\"triangle_count\""), std::string::npos);
}

TEST_F(Sphctl, LoadGoodAndBadSceneFiles) {
  const std::string dir = ::testing::TempDir();
  const std::string good = dir + "sphctl-good-scene.json", bad = dir + "sphctl-bad-scene.json";
  std::ofstream(good) << R"({"name": "ball", "spheres": [{"centre": [0, 0, 0], "radius": 0.12}],
                             "parameters": {"particle_count": 300}})";
  std::ofstream(bad) << R"({"name": "ball", "spheres": [{"centre": [0, 0], "radius": 0.1}]})";
  auto r = ctl({"load", good});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = ctl({"get", "--json"});
  EXPECT_NE(r.out.find("\"scene_name\":\"ball\""), std::string::npos);
  r = ctl({"load", bad});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("BAD_SCENE"), std::string::npos) << r.err;
  r = ctl({"load", dir + "no-such-file.json"});
  EXPECT_EQ(r.exit_code, 2);
}

TEST(SphctlNoServer, ExitCode3) {
  auto r = run_program(kSphctlBin, {"--cmd", "tcp://127.0.0.1:9", "--timeout", "0.3", "get"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("no reply"), std::string::npos) << r.err;
  r = run_program(kSphctlBin,
                  {"--pub", "tcp://127.0.0.1:9", "--timeout", "0.3", "watch", "--frames", "1"});
  EXPECT_EQ(r.exit_code, 3);
}

}  // namespace
}  // namespace sph::test
