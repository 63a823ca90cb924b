#include "sph/simulation.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>

#include "bodies.h"
#include "container.h"
#include "dfsph_solver.h"
#include "fluid_fill.h"
#include "integrate_stage.h"
#include "parallel.h"
#include "sph/time_step_limits.h"
#include "stages.h"
#include "surface_calibration.h"
#include "wall_ghosts.h"

namespace sph {
namespace {

using Clock = std::chrono::steady_clock;

// What one sub-step did: the dt it took, and whether the guard accepted the result (a rejected
// sub-step is rolled back by the caller and retried with half the dt).
struct SubstepResult {
  double dt = 0;
  bool accepted = false;
};

// A step of the user's time_step is split into at most this many sub-steps; when the stability
// limits ask for more (stiffness 1e7, say) the step advances less simulated time instead of
// taking unbounded wall time, and StepStats::dt shows what was advanced.
constexpr int kMaxSubsteps = 64;
// A failing sub-step is retried with half the dt at most this many times.
constexpr int kMaxRetries = 16;

void check_all(const Parameters& params) {
  for (const ParameterInfo& info : parameter_table())
    if (auto err = check_parameter(info, params.*(info.field))) throw std::invalid_argument(*err);
}

}  // namespace

std::string_view to_string(Stage stage) {
  switch (stage) {
    case Stage::neighbours:
      return "neighbours";
    case Stage::density:
      return "density";
    case Stage::colour_field:
      return "colour_field";
    case Stage::forces:
      return "forces";
    case Stage::integrate:
      return "integrate";
    case Stage::boundary:
      return "boundary";
    case Stage::divergence_solve:
      return "divergence_solve";
    case Stage::density_solve:
      return "density_solve";
    case Stage::count:
      break;
  }
  return "unknown";
}

// Runs one stage of a sub-step, adding its wall time to the step's statistics.
template <class Run>
void timed(StepStats& s, Stage stage, Run&& run) {
  const auto t0 = Clock::now();
  run();
  s.stage_ms[int(stage)] += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  s.stage_ran[int(stage)] = true;
}

struct Simulation::Impl {
  SceneDesc scene;
  Parameters requested;  // as last set
  Parameters active;     // in use: requested, except restart values wait for restart()
  Particles particles;
  Particles backup;  // state before the current sub-step, for the guard's roll-back
  NeighbourGrid grid;
  FluidFields fields;
  std::vector<CandidateBuffer> buffers;
  std::vector<std::uint32_t> order;
  std::vector<Eigen::Vector3f> surface_accel;
  Kernels kernels{1.0f};
  WallGhosts ghosts;
  Bodies bodies;  // the scene's solid bodies; inactive (and skipped) without any
  NeighbourList neighbours;
  std::vector<PairRecord> records;
  Particles reorder_scratch;
  SurfaceFields surface_fields;
  std::optional<SurfaceCalibration> surface;  // measured by the first sub-step with sigma > 0
  DfsphFields dfsph;
  std::vector<Eigen::Vector3f> velocity_before;  // DFSPH: after the divergence-free solve
  float h = 0, d = 0;
  Eigen::Vector3f cell{0, 0, 0};  // the initial lattice's spacing per axis
  // The particle mass, calibrated per solver to its density kernel (fluid_fill.h): switching the
  // solver keeps the particles and takes the other solver's mass, so that either sums rho0 at rest.
  float mueller_mass = 0, dfsph_mass = 0;
  float mass() const { return solver_of(active) == Solver::dfsph ? dfsph_mass : mueller_mass; }
  double time = 0, angle = 0;
  std::uint64_t frame = 0, guard_events = 0;
  StepStats stats;

  void rebuild();
  Container container() const;
  Eigen::Quaternionf orientation() const;
  void sanitize_input();
  SubstepResult substep(double cap, double remaining, StepStats& s);
  // The stages' view of this simulation for one sub-step in `box` (which must outlive it); measures
  // the surface calibration on the first sub-step with sigma > 0.
  StageContext context(const Container& box);
  SubstepResult dfsph_substep(double cap, double remaining, StepStats& s);
  // Bodies: their boundary particles onto the ghosts before the neighbour stage, and the
  // projection out of them after the walls' collision (bodies.h). Nothing without bodies.
  void place_bodies(const Container& box);
  void keep_out_of_bodies(StepStats& s);
  void finish_stats(StepStats& s) const;
  // The projection of a body moved by set_body_pose, counted into the next step's statistics.
  int pending_corrections = 0;
  double pending_deepest = 0;
  std::size_t last_add_removed = 0;
};

namespace {

// Removes the particles whose flag is set, keeping the others in their order (every array).
void remove_particles(Particles& ps, const std::vector<char>& gone) {
  std::size_t kept = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (gone[i]) continue;
    ps.position[kept] = ps.position[i];
    ps.velocity[kept] = ps.velocity[i];
    ps.accel[kept] = ps.accel[i];
    ps.density[kept] = ps.density[i];
    ps.pressure[kept] = ps.pressure[i];
    ps.dfsph_density_kappa[kept] = ps.dfsph_density_kappa[i];
    ps.dfsph_divergence_kappa[kept] = ps.dfsph_divergence_kappa[i];
    ++kept;
  }
  ps.resize(kept);
}

}  // namespace

void Simulation::Impl::rebuild() {
  active = requested;
  scene.params = requested;
  FluidLattice lattice = fill_fluid(scene, std::size_t(active.particle_count));
  d = lattice.spacing;
  cell = lattice.cell;
  h = float(active.support_ratio) * d;
  kernels = Kernels(h);
  bodies.build(scene, lattice.cell, h);
  if (bodies.active()) bodies.remove_fluid_inside(lattice.position, lattice.velocity);
  mueller_mass = calibrated_mass(float(active.rest_density), lattice.cell, kernels.density);
  dfsph_mass = calibrated_mass(float(active.rest_density), lattice.cell, kernels.cubic);
  surface.reset();
  particles.resize(lattice.position.size());
  particles.position = std::move(lattice.position);
  particles.velocity = std::move(lattice.velocity);
  std::fill(particles.accel.begin(), particles.accel.end(), Eigen::Vector3f::Zero());
  std::fill(particles.density.begin(), particles.density.end(), float(active.rest_density));
  std::fill(particles.pressure.begin(), particles.pressure.end(), 0.0f);
  std::fill(particles.dfsph_density_kappa.begin(), particles.dfsph_density_kappa.end(), 0.0f);
  std::fill(particles.dfsph_divergence_kappa.begin(), particles.dfsph_divergence_kappa.end(), 0.0f);
  time = angle = 0;
  frame = guard_events = 0;
  pending_corrections = 0;
  pending_deepest = 0;
  last_add_removed = 0;
  stats = StepStats{};
}

Eigen::Quaternionf Simulation::Impl::orientation() const {
  if (angle == 0) return Eigen::Quaternionf::Identity();
  return Eigen::Quaternionf(Eigen::AngleAxisf(float(angle), scene.rotation_axis.normalized()));
}

Container Simulation::Impl::container() const {
  Container box;
  box.half_size = 0.5f * scene.box_size;
  box.orientation = orientation();
  box.angular_velocity = float(active.rotation_speed) * scene.rotation_axis.normalized();
  box.restitution = float(active.restitution);
  box.margin = std::max(1e-4f * h, 1e-6f * box.half_size.maxCoeff());
  // DFSPH's walls are the mirror images, and the cubic spline's gradient vanishes at r = 0: a
  // particle the collision put on the wall plane would sit on its own image, which then pushes it
  // nowhere. A quarter spacing keeps the image at d/2, near the gradient's peak (h/3 = 2d/3).
  if (solver_of(active) == Solver::dfsph) box.margin = std::max(box.margin, 0.25f * d);
  return box;
}

// Values a caller wrote through particles_mutable() may be anything: non-finite values are
// replaced (position: the box centre, others: zero) and particles outside are put inside.
void Simulation::Impl::sanitize_input() {
  const std::ptrdiff_t n = std::ptrdiff_t(particles.size());
#pragma omp parallel for schedule(static) if (n > 20000)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    if (!particles.position[i].allFinite()) particles.position[i].setZero();
    if (!particles.velocity[i].allFinite()) particles.velocity[i].setZero();
    if (!particles.accel[i].allFinite()) particles.accel[i].setZero();
  }
  enforce_container(container(), particles);
}

StageContext Simulation::Impl::context(const Container& box) {
  if (active.surface_tension > 0 && !surface) surface = surface_calibration(active.support_ratio);
  const SurfaceCalibration constants = surface.value_or(SurfaceCalibration{});
  return StageContext{.particles = particles,
                      .fields = fields,
                      .grid = grid,
                      .buffers = buffers,
                      .order = order,
                      .surface_accel = surface_accel,
                      .kernels = kernels,
                      .mass = mass(),
                      .params = active,
                      .box = box,
                      .ghosts = ghosts,
                      .surface = surface_fields,
                      .surface_weight = constants.weight,
                      .surface_layer_length = constants.layer_length_h,
                      .neighbours = &neighbours,
                      .records = &records,
                      .reorder_scratch = &reorder_scratch};
}

void Simulation::Impl::place_bodies(const Container& box) {
  if (!bodies.active()) {
    ghosts.body_positions = {};
    ghosts.body_velocities = {};
    ghosts.body_masses = {};
    return;
  }
  bodies.place(box, particles, h);
  ghosts.body_positions = bodies.positions();
  ghosts.body_velocities = bodies.velocities();
  ghosts.body_masses = bodies.masses();
}

void Simulation::Impl::keep_out_of_bodies(StepStats& s) {
  if (!bodies.active()) return;
  const Bodies::Contact contact = bodies.enforce(container(), particles);
  bodies.apply_impulses(container());
  s.body_corrections += contact.corrected;
  s.body_penetration_max = std::max(s.body_penetration_max, double(contact.deepest));
}

// One sub-step: the pipeline. cap bounds the dt; remaining is what is left of the user's step.
SubstepResult Simulation::Impl::substep(double cap, double remaining, StepStats& s) {
  if (solver_of(active) == Solver::dfsph) return dfsph_substep(cap, remaining, s);
  const Container box = container();
  const bool surface_tension = active.surface_tension > 0;
  StageContext ctx = context(box);
  const bool viscosity = active.viscosity > 0;

  timed(s, Stage::neighbours, [&] {
    place_bodies(box);
    sort_by_cell(ctx);
  });
  timed(s, Stage::density, [&] {
    compute_density(ctx);
    if (bodies.active()) bodies.mueller_boundary(ctx);
  });
  if (surface_tension) timed(s, Stage::colour_field, [&] { compute_surface_tension(ctx); });
  timed(s, Stage::forces, [&] {
    const bool friction = bodies.active() && viscosity;
    if (friction) bodies.friction_velocities(ctx, float(active.wall_slip));
    compute_forces(ctx, viscosity, surface_tension);
    if (friction) {
      bodies.viscous_forces(ctx);
      bodies.body_velocities(ctx);
    }
  });

  SubstepResult result{.dt = std::min(cap, remaining), .accepted = true};
  timed(s, Stage::integrate, [&] {
    if (active.adaptive_time_step != 0) {
      const MotionBounds mb = motion_bounds(particles);
      // A moving body's boundary particles are as fast as its points (bodies.h: max_speed).
      const double speed = mb.max_speed + (bodies.active() ? bodies.max_speed() : 0.0);
      const double limit = stability_limits(active, h, speed, mb.max_accel).smallest();
      // Equal sub-steps: ceil(remaining / limit) of them, rather than a sliver at the end.
      if (limit < result.dt) result.dt = std::min(cap, remaining / std::ceil(remaining / limit));
    }
    result.accepted = integrate(particles, float(result.dt), 0.5f * scene.box_size.minCoeff());
  });
  if (!result.accepted) return result;
  angle = std::fmod(angle + active.rotation_speed * result.dt, 2 * std::numbers::pi);
  timed(s, Stage::boundary, [&] {  // at the new angle
    if (bodies.active()) bodies.advance(float(result.dt), box, container(), float(active.gravity));
    s.wall_penetration_max =
        std::max(s.wall_penetration_max, double(enforce_container(container(), particles)));
    keep_out_of_bodies(s);
  });
  return result;
}

// One DFSPH sub-step (Bender & Koschier 2017, Algorithm 1, started at its neighbour search):
// neighbours, density and alpha at the new positions; the divergence-free solve on the velocities
// the last position update used; non-pressure accelerations and the CFL step; predicted
// velocities; the constant-density solve; the position update and the wall collision.
SubstepResult Simulation::Impl::dfsph_substep(double cap, double remaining, StepStats& s) {
  const Container box = container();
  const bool surface_tension = active.surface_tension > 0;
  StageContext ctx = context(box);
  const int max_iterations = int(active.dfsph_max_iterations);
  const std::size_t n = particles.size();

  timed(s, Stage::neighbours, [&] {
    place_bodies(box);
    sort_by_cell(ctx);
  });
  timed(s, Stage::density, [&] {
    compute_density(ctx, kernels.cubic, dfsph);
    if (bodies.active()) bodies.dfsph_boundary(ctx);
  });

  // The step (2017, Sect. 4.4): CFL on the largest speed, dt <= 0.4 d / v_max, and the distance
  // the last accelerations move a particle within 0.4 d; the viscous and surface tension limits
  // of the explicit terms still hold (time_step_limits.h). The user's time_step is the largest.
  SubstepResult result{.dt = std::min(cap, remaining), .accepted = true};
  {
    const MotionBounds mb = motion_bounds(particles);
    const StabilityLimits explicit_terms = stability_limits(active, h, mb.max_speed, mb.max_accel);
    double limit = std::min(explicit_terms.viscous, explicit_terms.surface_tension);
    // The speed is relative to the walls too: a rotating wall sweeps towards the fluid at up to
    // |omega| times the box's half diagonal (tests/sim: DfsphScene.NoParticleGetsBeyondTheWalls
    // OfTheFastestRotatingTank).
    const double wall_speed = std::abs(active.rotation_speed) * 0.5 * scene.box_size.norm();
    const double body_speed = bodies.active() ? bodies.max_speed() : 0.0;
    const double speed = mb.max_speed + wall_speed + body_speed;
    if (speed > 0) limit = std::min(limit, 0.4 * d / speed);
    if (mb.max_accel > 0) limit = std::min(limit, std::sqrt(0.8 * d / mb.max_accel));
    // Deep water: dt <= 0.45 d / sqrt(g H), H the deepest water (deepest_water). Above a
    // threshold step the particles at depth start to jitter while the water stays put; measured
    // between 0.46 and 0.67 d / sqrt(g H) for columns 0.1-0.2 m deep at d = 6.25-12.5 mm
    // (docs/performance.md, "DFSPH: deep water at rest"). The water is no deeper than the
    // particles' extent (the neighbour grid's, built this sub-step) plus their own size, so the
    // columns are counted only when that could bind.
    const double g = std::abs(active.gravity);  // water on the ceiling is deep too
    const auto deep_water_limit = [&](double depth) { return 0.45 * d / std::sqrt(g * depth); };
    if (active.adaptive_time_step != 0 && g > 0 &&
        deep_water_limit(double(grid.extent().y()) + 2 * d) < std::min(limit, result.dt)) {
      const double depth =
          deepest_water(particles, cell.x(), cell.z(), mass() / float(active.rest_density));
      if (depth > 0) limit = std::min(limit, deep_water_limit(depth));
    }
    if (active.adaptive_time_step != 0 && limit < result.dt)
      result.dt = std::min(cap, remaining / std::ceil(remaining / limit));
  }
  const double dt = result.dt;

  SolveResult divergence, density;
  timed(s, Stage::divergence_solve, [&] {
    compute_alpha(ctx, dfsph);
    divergence =
        divergence_solve(ctx, dfsph, dt, active.dfsph_divergence_tolerance, max_iterations, true);
    // Viscosity sees the wall's slip; the solves saw free-slip images.
    ghosts.refresh_velocities(fields, box, float(active.wall_slip));
  });
  if (surface_tension) timed(s, Stage::colour_field, [&] { compute_surface_tension(ctx); });
  timed(s, Stage::forces, [&] {
    // Non-pressure accelerations only: the solves carry the pressure (density_solve sets the
    // particles' pressure).
    const bool friction = bodies.active() && active.viscosity > 0;
    if (friction) bodies.friction_velocities(ctx, float(active.wall_slip));
    compute_forces(ctx, active.viscosity > 0, surface_tension, /*with_pressure=*/false);
    if (friction) {
      bodies.viscous_forces(ctx);
      bodies.body_velocities(ctx);  // the density solve's D rho / Dt takes the body's own
    }
  });
  timed(s, Stage::density_solve, [&] {
    const float fdt = float(dt);
    velocity_before.resize(n);
    const std::ptrdiff_t sn = std::ptrdiff_t(n);
#pragma omp parallel for schedule(static) if (sn > kParallelAbove)
    for (std::ptrdiff_t i = 0; i < sn; ++i) {
      velocity_before[i] = particles.velocity[i];
      particles.velocity[i] += fdt * particles.accel[i];
    }
    density = density_solve(ctx, dfsph, dt, active.dfsph_density_tolerance, max_iterations, true);
    if (bodies.active()) bodies.dfsph_forces(ctx, dfsph);
      // The integrator then takes v = v_before + dt a: the corrected velocity.
#pragma omp parallel for schedule(static) if (sn > kParallelAbove)
    for (std::ptrdiff_t i = 0; i < sn; ++i) {
      particles.accel[i] = (particles.velocity[i] - velocity_before[i]) / fdt;
      particles.velocity[i] = velocity_before[i];
    }
  });
  s.density_iterations += density.iterations;
  s.divergence_iterations += divergence.iterations;
  s.solver_density_error = density.error;
  s.solver_divergence_error = divergence.error;
  s.iteration_cap_hits += int(density.capped) + int(divergence.capped);

  timed(s, Stage::integrate, [&] {
    result.accepted = integrate(particles, float(dt), 0.5f * scene.box_size.minCoeff());
  });
  if (!result.accepted) return result;
  angle = std::fmod(angle + active.rotation_speed * dt, 2 * std::numbers::pi);
  timed(s, Stage::boundary, [&] {  // at the new angle
    if (bodies.active()) bodies.advance(float(dt), box, container(), float(active.gravity));
    s.wall_penetration_max =
        std::max(s.wall_penetration_max, double(enforce_container(container(), particles)));
    keep_out_of_bodies(s);
  });
  return result;
}

void Simulation::Impl::finish_stats(StepStats& s) const {
  const double rho0 = active.rest_density;
  double err_sum = 0, err_max = -1e300, v2max = 0, ke = 0;
  const std::ptrdiff_t n = std::ptrdiff_t(particles.size());
#pragma omp parallel for reduction(+ : err_sum, ke) reduction(max : err_max, v2max) if (n > kParallelAbove)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const double err = (particles.density[i] - rho0) / rho0;
    const double v2 = particles.velocity[i].squaredNorm();
    err_sum += err;
    err_max = std::max(err_max, err);
    v2max = std::max(v2max, v2);
    ke += v2;
  }
  s.density_error_mean = n > 0 ? err_sum / double(n) : 0;
  s.density_error_max = n > 0 ? err_max : 0;
  s.max_speed = std::sqrt(v2max);
  s.kinetic_energy = 0.5 * mass() * ke;
  s.particles_outside = count_outside(container(), particles);
  s.body_inside = bodies.active() ? bodies.count_inside(container(), particles) : 0;
  s.guard_events = guard_events;
  s.solver = int(active.solver);
}

Simulation::Simulation(const SceneDesc& scene) : impl_(std::make_unique<Impl>()) {
  load(scene);
}
Simulation::~Simulation() = default;
Simulation::Simulation(Simulation&&) noexcept = default;
Simulation& Simulation::operator=(Simulation&&) noexcept = default;

void Simulation::load(const SceneDesc& scene) {
  if (std::string err = validate_scene(scene); !err.empty()) throw std::invalid_argument(err);
  check_all(scene.params);
  impl_->scene = scene;
  impl_->requested = scene.params;
  impl_->rebuild();
}

void Simulation::set_parameters(const Parameters& params) {
  check_all(params);
  Impl& m = *impl_;
  // DFSPH's warm starts carry the last solve's stiffness; after a stretch under the other solver
  // they belong to another flow, so a switch starts the solves from zero.
  if (params.solver != m.active.solver) {
    auto& ps = m.particles;
    std::fill(ps.dfsph_density_kappa.begin(), ps.dfsph_density_kappa.end(), 0.0f);
    std::fill(ps.dfsph_divergence_kappa.begin(), ps.dfsph_divergence_kappa.end(), 0.0f);
  }
  m.requested = params;
  for (const ParameterInfo& info : parameter_table())
    if (!info.needs_restart) m.active.*(info.field) = params.*(info.field);
}

const Parameters& Simulation::parameters() const {
  return impl_->requested;
}
void Simulation::restart() {
  impl_->rebuild();
}

const StepStats& Simulation::step() {
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  StepStats s;
  s.body_corrections = m.pending_corrections;
  s.body_penetration_max = m.pending_deepest;
  m.pending_corrections = 0;
  m.pending_deepest = 0;
  const std::size_t threads = std::size_t(std::max(1, omp_get_max_threads()));
  if (m.buffers.size() < threads) m.buffers.resize(threads);
  m.sanitize_input();

  const double target = m.active.time_step;
  double remaining = target;
  while (remaining > 1e-9 * target && s.substeps < kMaxSubsteps) {
    m.backup = m.particles;
    SubstepResult r = m.substep(remaining, remaining, s);
    for (int retry = 0; !r.accepted && retry < kMaxRetries; ++retry) {
      // Guard: roll back and retry with half the dt that failed.
      ++m.guard_events;
      m.particles = m.backup;
      r = m.substep(r.dt / 2, remaining, s);
    }
    if (!r.accepted) {
      // Even tiny steps fail: keep the last good state and give up this step's remaining time.
      ++m.guard_events;
      m.particles = m.backup;
      break;
    }
    remaining -= r.dt;
    m.time += r.dt;
    s.dt += r.dt;
    ++s.substeps;
  }
  ++m.frame;
  m.finish_stats(s);
  s.wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  m.stats = s;
  return m.stats;
}

const StepStats& Simulation::last_stats() const {
  return impl_->stats;
}
double Simulation::time() const {
  return impl_->time;
}
std::uint64_t Simulation::frame() const {
  return impl_->frame;
}
const Particles& Simulation::particles() const {
  return impl_->particles;
}
Particles& Simulation::particles_mutable() {
  return impl_->particles;
}
const SceneDesc& Simulation::scene() const {
  return impl_->scene;
}
Eigen::Quaternionf Simulation::orientation() const {
  return impl_->orientation();
}
float Simulation::support_radius() const {
  return impl_->h;
}
float Simulation::spacing() const {
  return impl_->d;
}
Eigen::Vector3f Simulation::cell() const {
  return impl_->cell;
}
float Simulation::particle_mass() const {
  return impl_->mass();
}
const std::vector<BodyForce>& Simulation::body_forces() const {
  return impl_->bodies.forces();
}
std::vector<SurfaceLoad> Simulation::body_surface_loads(std::size_t b) const {
  return impl_->bodies.surface_loads(b);
}
std::vector<Eigen::Vector3f> Simulation::body_boundary_particles(std::size_t b) const {
  return impl_->bodies.boundary_particles(b);
}

std::vector<BodyState> Simulation::bodies() const {
  return impl_->bodies.states();
}

std::uint32_t Simulation::add_body(const BodyDesc& desc) {
  Impl& m = *impl_;
  const std::uint32_t id = m.bodies.add(desc);
  const std::size_t b = m.bodies.body_count() - 1;
  const Eigen::Matrix3f box_from_world = m.orientation().toRotationMatrix().transpose();
  std::vector<char> gone(m.particles.size(), 0);
  std::size_t count = 0;
  for (std::size_t i = 0; i < m.particles.size(); ++i)
    if (m.bodies.contains(b, box_from_world * m.particles.position[i], 0)) {
      gone[i] = 1;
      ++count;
    }
  if (count == m.particles.size()) {
    m.bodies.discard_last();
    throw std::invalid_argument("body " + std::to_string(id) +
                                ": it would take the place of all the fluid");
  }
  if (count > 0) remove_particles(m.particles, gone);
  m.last_add_removed = count;
  return id;
}

void Simulation::remove_body(std::uint32_t id) {
  impl_->bodies.remove(id);
}

void Simulation::set_body_pose(std::uint32_t id, const Eigen::Vector3f& position,
                               const Eigen::Quaternionf& orientation) {
  Impl& m = *impl_;
  m.bodies.set_pose(id, position, orientation);
  const Bodies::Contact c =
      m.bodies.enforce(m.container(), m.particles, std::ptrdiff_t(m.bodies.index_of(id)));
  m.pending_corrections += c.corrected;
  m.pending_deepest = std::max(m.pending_deepest, double(c.deepest));
}

void Simulation::set_body_velocity(std::uint32_t id, const Eigen::Vector3f& velocity,
                                   const Eigen::Vector3f& angular_velocity) {
  impl_->bodies.set_velocity(id, velocity, angular_velocity);
}

std::size_t Simulation::fluid_removed_by_last_add() const {
  return impl_->last_add_removed;
}

}  // namespace sph
