// sph-meshbench: surface mesh time, triangle count and bytes per mesh frame for the built-in dam
// break, stepped to a developed state, at the given grid spacings (in units of h).
//
//   sph-meshbench [--particles 50000] [--settle 0.4] [--spacings 0.5,0.25] [--repeats 30]
//                 [--threads 0,1]   (OpenMP threads per run; 0 = all)
//                 [--kernel-scales 1] (field kernel radius in units of h, see surface_mesh.h)
//                 [--snapshot FILE] (reuse the stepped positions saved there by an earlier run
//                                    with the same --particles and --settle; saved when absent)
//
// The machine may be shared: the load average before and after is printed with the figures, and
// CPU time per build is given beside wall time (CPU time is less sensitive to other processes).
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sph/scene.h"
#include "sph/simulation.h"
#include "sph/surface_mesh.h"
#include "sph/surface_mesh_check.h"

namespace {

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return one + " " + five + " " + fifteen;
}

double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
}

// A snapshot file: particle count and settle time, then the packed positions.
bool load_snapshot(const std::string& path, std::size_t n, double settle, std::vector<float>& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::uint64_t count = 0;
  double time = 0;
  in.read(reinterpret_cast<char*>(&count), sizeof count);
  in.read(reinterpret_cast<char*>(&time), sizeof time);
  if (!in || count != n || time != settle)
    throw std::runtime_error("snapshot " + path + " was saved for another --particles or --settle");
  out.resize(3 * n);
  in.read(reinterpret_cast<char*>(out.data()), std::streamsize(out.size() * sizeof(float)));
  if (!in) throw std::runtime_error("snapshot " + path + " is truncated");
  return true;
}

void save_snapshot(const std::string& path, double settle, const std::vector<float>& positions) {
  std::ofstream out(path, std::ios::binary);
  const std::uint64_t count = positions.size() / 3;
  out.write(reinterpret_cast<const char*>(&count), sizeof count);
  out.write(reinterpret_cast<const char*>(&settle), sizeof settle);
  out.write(reinterpret_cast<const char*>(positions.data()),
            std::streamsize(positions.size() * sizeof(float)));
  if (!out) throw std::runtime_error("cannot write snapshot " + path);
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Times the surface mesher on a developed dam break"};
  int particles = 50000;
  double settle = 0.4;
  std::vector<double> spacings{0.5, 0.25};
  int repeats = 30;
  std::vector<int> thread_counts{0, 1};
  app.add_option("--particles", particles, "particles in the dam break")
      ->check(CLI::Range(1, 2000000));
  app.add_option("--settle", settle, "simulated time to step before meshing, s")
      ->check(CLI::Range(0.0, 10.0));
  app.add_option("--spacings", spacings, "grid spacings in units of h")
      ->delimiter(',')
      ->check(CLI::Range(0.1, 2.0));
  app.add_option("--repeats", repeats, "timed builds per spacing")->check(CLI::Range(1, 10000));
  app.add_option("--threads", thread_counts, "OpenMP threads per run, 0 = all")
      ->delimiter(',')
      ->check(CLI::Range(0, 256));
  std::vector<double> kernel_scales{1.0};
  app.add_option("--kernel-scales", kernel_scales, "field kernel radii in units of h")
      ->delimiter(',')
      ->check(CLI::Range(0.5, 4.0));
  std::string snapshot;
  app.add_option("--snapshot", snapshot, "file to reuse (or save) the stepped positions");
  CLI11_PARSE(app, argc, argv);
  const int all_threads = omp_get_max_threads();

  try {
    sph::SceneDesc scene = sph::default_scene();
    scene.params.particle_count = particles;
    sph::Simulation sim(scene);
    std::printf("dam break: %zu particles, h = %.4f m, d = %.4f m, box %.2f x %.2f x %.2f m\n",
                sim.particles().size(), sim.support_radius(), sim.spacing(), scene.box_size.x(),
                scene.box_size.y(), scene.box_size.z());
    std::vector<float> positions;
    if (!snapshot.empty() && load_snapshot(snapshot, sim.particles().size(), settle, positions)) {
      std::printf("positions at t = %.3f s read from %s\n", settle, snapshot.c_str());
    } else {
      const auto t0 = std::chrono::steady_clock::now();
      while (sim.time() < settle) sim.step();
      const double step_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("stepped to t = %.3f s in %llu steps (%.1f s wall)\n", sim.time(),
                  static_cast<unsigned long long>(sim.frame()), step_s);
      const float* p = sim.particles().position_data();
      positions.assign(p, p + 3 * sim.particles().size());
      if (!snapshot.empty()) save_snapshot(snapshot, settle, positions);
    }
    const char* wait_policy = std::getenv("OMP_WAIT_POLICY");
    std::printf("OMP_WAIT_POLICY=%s (passive keeps idle threads off a shared CPU)\n",
                wait_policy ? wait_policy : "(unset: spin, then sleep)");
    std::printf("fluid volume n d^3 = %.4f m^3; load average before timing: %s\n",
                double(sim.particles().size()) * std::pow(double(sim.spacing()), 3),
                load_average().c_str());

    for (double kernel_scale : kernel_scales)
      for (int threads : thread_counts)
        for (double spacing : spacings) {
          omp_set_num_threads(threads > 0 ? threads : all_threads);
          sph::SurfaceMeshSettings s;
          s.support_radius = sim.support_radius();
          s.spacing = sim.spacing();
          s.grid_spacing = float(spacing) * sim.support_radius();
          s.box_size = sim.scene().box_size;
          s.orientation = sim.orientation();
          s.kernel_scale = float(kernel_scale);
          sph::SurfaceMesher mesher;
          sph::SurfaceMesh mesh;
          const float* p = positions.data();
          const std::size_t n = positions.size() / 3;
          mesher.build(p, n, s, mesh);  // warm-up: buffers grow to size once
          std::vector<double> wall, field, contour;
          const double cpu0 = process_cpu_ms();
          for (int r = 0; r < repeats; ++r) {
            const auto a = std::chrono::steady_clock::now();
            mesher.build(p, n, s, mesh);
            wall.push_back(
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a)
                    .count());
            field.push_back(mesher.last_stats().field_ms);
            contour.push_back(mesher.last_stats().contour_ms);
          }
          const double cpu_per_build = (process_cpu_ms() - cpu0) / repeats;
          const std::size_t bytes = (mesh.vertices.size() + mesh.normals.size()) * sizeof(float) +
                                    mesh.indices.size() * sizeof(std::uint32_t);
          const std::string problem = sph::topology_problem(mesh, 0.0);
          const sph::SurfaceMeshStats& st = mesher.last_stats();
          std::printf(
              "\ngrid spacing h*%.3g = %.4f m, kernel radius %.3g h, %d threads (%d builds)\n",
              spacing, s.grid_spacing, kernel_scale, omp_get_max_threads(), repeats);
          std::printf("  mesh time   median %.2f ms, min %.2f, p90 %.2f, max %.2f (wall)\n",
                      percentile(wall, 0.5), percentile(wall, 0.0), percentile(wall, 0.9),
                      percentile(wall, 1.0));
          std::printf("  split       field %.2f ms + contour %.2f ms (medians)\n",
                      percentile(field, 0.5), percentile(contour, 0.5));
          std::printf("  cpu time    %.2f ms per build, all threads\n", cpu_per_build);
          std::printf("  mesh        %zu triangles, %zu vertices, %zu bytes per frame (%.2f MB)\n",
                      mesh.triangle_count(), mesh.vertex_count(), bytes, double(bytes) / 1e6);
          std::printf(
              "  sparse      %zu of %zu blocks sampled, %zu splats (particles + wall images)\n",
              st.active_blocks, st.grid_blocks, st.splats);
          std::printf("  topology    %s, enclosed volume %.4f m^3\n",
                      problem.empty() ? "closed 2-manifold" : problem.c_str(),
                      sph::enclosed_volume(mesh));
        }
    std::printf("\nload average after timing: %s\n", load_average().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sph-meshbench: %s\n", e.what());
    return 1;
  }
  return 0;
}
