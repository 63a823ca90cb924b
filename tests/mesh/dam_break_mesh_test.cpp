// The mesher on the solver's own output: a dam break a little after release, with particles off
// any lattice, splashing against the far wall and spreading on the floor.
#include <gtest/gtest.h>

#include <cmath>

#include "sph/scene.h"
#include "sph/simulation.h"
#include "sph/surface_mesh.h"
#include "sph/surface_mesh_check.h"

namespace sph {
namespace {

TEST(DamBreakMesh, IsClosedAndHoldsTheFluidsVolume) {
  SceneDesc scene = default_scene();
  scene.params.particle_count = 2500;
  Simulation sim(scene);
  while (sim.time() < 0.1) sim.step();

  SurfaceMeshSettings s;
  s.support_radius = sim.support_radius();
  s.spacing = sim.spacing();
  s.grid_spacing = 0.5f * sim.support_radius();
  s.box_size = sim.scene().box_size;
  s.orientation = sim.orientation();
  SurfaceMesher mesher;
  SurfaceMesh mesh;
  mesher.build(sim.particles().position_data(), sim.particles().size(), s, mesh);

  ASSERT_GT(mesh.triangle_count(), 500u);
  EXPECT_EQ(topology_problem(mesh, 1e-7 * s.grid_spacing * s.grid_spacing), "");
  // The fluid's volume is about n d^3 (the solver keeps the density near rho0); splashes thinner
  // than the kernel vanish from the surface, so allow 10%.
  const double fluid = double(sim.particles().size()) * std::pow(double(sim.spacing()), 3);
  EXPECT_NEAR(enclosed_volume(mesh), fluid, 0.10 * fluid);
  const auto half = 0.5f * s.box_size.array() + 1e-5f;
  for (std::size_t i = 0; i < mesh.vertex_count(); ++i)
    ASSERT_TRUE((mesh_vertex(mesh, i).array().abs() <= half).all()) << "vertex outside the box";
}

}  // namespace
}  // namespace sph
