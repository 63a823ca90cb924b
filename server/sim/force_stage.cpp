#include <omp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "stages.h"

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

namespace sph {
namespace {

// The dummy record of the lists' padding: far from every particle (its r^2 ~ 3e30 is finite) and
// with nothing to give; the loops mask it out by r < h like any pair beyond h.
constexpr float kFar = 1e15f;

// The packed attributes of every index of the neighbour lists (neighbour_list.h: PairRecord):
// the fluid's velocities straight from the particles, the ghosts' from their fields.
void pack_records(const Particles& ps, const FluidFields& f, const FluidFields& g,
                  std::size_t ghosts, bool velocities, std::vector<PairRecord>& records) {
  const std::size_t n = ps.size();
  records.resize(n + ghosts + 1);
  const std::ptrdiff_t total = std::ptrdiff_t(n + ghosts);
#pragma omp parallel for schedule(static) if (total > 20000)
  for (std::ptrdiff_t j = 0; j < total; ++j) {
    PairRecord& r = records[std::size_t(j)];
    if (std::size_t(j) < n) {
      r.x = f.x[j], r.y = f.y[j], r.z = f.z[j];
      r.inv_density = f.inv_density[j];
      r.pressure_density = f.pressure_density[j];
      const Eigen::Vector3f v = velocities ? ps.velocity[j] : Eigen::Vector3f::Zero();
      r.vx = v.x(), r.vy = v.y(), r.vz = v.z();
    } else {
      const std::size_t k = std::size_t(j) - n;
      r.x = g.x[k], r.y = g.y[k], r.z = g.z[k];
      r.inv_density = g.inv_density[k];
      r.pressure_density = g.pressure_density[k];
      if (velocities)
        r.vx = g.vx[k], r.vy = g.vy[k], r.vz = g.vz[k];
      else
        r.vx = r.vy = r.vz = 0;
    }
  }
  records.back() = PairRecord{kFar, kFar, kFar, 0, 0, 0, 0, 0};
}

// The sums of one particle over its neighbours.
struct ForceSums {
  float px = 0, py = 0, pz = 0;  // pressure: sum (p_i/rho_j + p_j/rho_j) (h^2 - r^2)^2 r_vec
  float vx = 0, vy = 0, vz = 0;  // viscosity: sum (h - r) (v_j - v_i) / rho_j
  int close = 0;                 // pairs inside r* (not the particle itself)
};

struct ForceConstants {
  float h, h2, core2;
};

// Particle i's sums over its (padded) list, 8 neighbours at a time: 8 aligned 32-byte loads and
// an 8 x 8 transpose give the 8 attributes of 8 neighbours as 8 vectors (gathers cost 2.5-3 times
// as much here; docs/performance.md).
template <bool kViscosity, bool kPressure>
ForceSums pair_sums(const NeighbourList& lists, const PairRecord* records, std::uint32_t i,
                    float p_i, const ForceConstants& k) {
  const PairRecord& self = records[i];
  const std::uint32_t* list = lists.padded(i);
  const std::uint32_t count = lists.padded_count(i);
  ForceSums out;
#if defined(__AVX2__) && defined(__FMA__)
  const __m256 xi = _mm256_set1_ps(self.x), yi = _mm256_set1_ps(self.y),
               zi = _mm256_set1_ps(self.z), pi = _mm256_set1_ps(p_i);
  const __m256 vxi = _mm256_set1_ps(self.vx), vyi = _mm256_set1_ps(self.vy),
               vzi = _mm256_set1_ps(self.vz);
  const __m256 H = _mm256_set1_ps(k.h), H2 = _mm256_set1_ps(k.h2), C2 = _mm256_set1_ps(k.core2);
  const __m256 zero = _mm256_setzero_ps();
  __m256 px = zero, py = zero, pz = zero, vx = zero, vy = zero, vz = zero;
  int close = 0;
  for (std::uint32_t q = 0; q < count; q += 8) {
    __m256 r[8];
    for (int u = 0; u < 8; ++u) r[u] = _mm256_load_ps(&records[list[q + u]].x);
    // Rows x y z 1/rho | p/rho vx vy vz -> one vector per attribute.
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    const __m256 s0 = _mm256_shuffle_ps(t0, t2, 0x44), s1 = _mm256_shuffle_ps(t0, t2, 0xEE);
    const __m256 s2 = _mm256_shuffle_ps(t1, t3, 0x44), s3 = _mm256_shuffle_ps(t1, t3, 0xEE);
    const __m256 s4 = _mm256_shuffle_ps(t4, t6, 0x44), s5 = _mm256_shuffle_ps(t4, t6, 0xEE);
    const __m256 s6 = _mm256_shuffle_ps(t5, t7, 0x44), s7 = _mm256_shuffle_ps(t5, t7, 0xEE);
    const __m256 xj = _mm256_permute2f128_ps(s0, s4, 0x20);
    const __m256 yj = _mm256_permute2f128_ps(s1, s5, 0x20);
    const __m256 zj = _mm256_permute2f128_ps(s2, s6, 0x20);
    const __m256 inv_rho_j = _mm256_permute2f128_ps(s3, s7, 0x20);
    const __m256 p_rho_j = _mm256_permute2f128_ps(s0, s4, 0x31);
    const __m256 dx = _mm256_sub_ps(xi, xj), dy = _mm256_sub_ps(yi, yj), dz = _mm256_sub_ps(zi, zj);
    const __m256 r2 = _mm256_fmadd_ps(dz, dz, _mm256_fmadd_ps(dy, dy, _mm256_mul_ps(dx, dx)));
    const __m256 near = _mm256_cmp_ps(r2, H2, _CMP_LT_OQ);
    if constexpr (kPressure) {
      const __m256 t = _mm256_sub_ps(H2, r2);  // grad W_poly6 ~ (h^2 - r^2)^2 r_vec
      const __m256 wp = _mm256_and_ps(
          near, _mm256_mul_ps(_mm256_fmadd_ps(pi, inv_rho_j, p_rho_j), _mm256_mul_ps(t, t)));
      px = _mm256_fmadd_ps(wp, dx, px), py = _mm256_fmadd_ps(wp, dy, py);
      pz = _mm256_fmadd_ps(wp, dz, pz);
      const __m256 inside =
          _mm256_and_ps(_mm256_cmp_ps(r2, C2, _CMP_LT_OQ), _mm256_cmp_ps(r2, zero, _CMP_GT_OQ));
      close += __builtin_popcount(unsigned(_mm256_movemask_ps(inside)));
    }
    if constexpr (kViscosity) {
      const __m256 vxj = _mm256_permute2f128_ps(s1, s5, 0x31);
      const __m256 vyj = _mm256_permute2f128_ps(s2, s6, 0x31);
      const __m256 vzj = _mm256_permute2f128_ps(s3, s7, 0x31);
      // lap W_visc ~ (h - r)
      const __m256 wv =
          _mm256_and_ps(near, _mm256_mul_ps(_mm256_sub_ps(H, _mm256_sqrt_ps(r2)), inv_rho_j));
      vx = _mm256_fmadd_ps(wv, _mm256_sub_ps(vxj, vxi), vx);
      vy = _mm256_fmadd_ps(wv, _mm256_sub_ps(vyj, vyi), vy);
      vz = _mm256_fmadd_ps(wv, _mm256_sub_ps(vzj, vzi), vz);
    }
  }
  const auto total = [](__m256 v) {
    __m128 a = _mm_add_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps(v, 1));
    a = _mm_add_ps(a, _mm_movehl_ps(a, a));
    a = _mm_add_ss(a, _mm_movehdup_ps(a));
    return _mm_cvtss_f32(a);
  };
  out.px = total(px), out.py = total(py), out.pz = total(pz);
  if constexpr (kViscosity) out.vx = total(vx), out.vy = total(vy), out.vz = total(vz);
  out.close = close;
#else
  const float pi = p_i;
  for (std::uint32_t q = 0; q < count; ++q) {
    const PairRecord& rj = records[list[q]];
    const float dx = self.x - rj.x, dy = self.y - rj.y, dz = self.z - rj.z;
    const float r2 = dx * dx + dy * dy + dz * dz;
    if (!(r2 < k.h2)) continue;
    if constexpr (kPressure) {
      const float t = k.h2 - r2;
      const float wp = (pi * rj.inv_density + rj.pressure_density) * t * t;
      out.px += wp * dx, out.py += wp * dy, out.pz += wp * dz;
      if (r2 < k.core2 && r2 > 0) ++out.close;
    }
    if constexpr (kViscosity) {
      const float wv = (k.h - std::sqrt(r2)) * rj.inv_density;
      out.vx += wv * (rj.vx - self.vx), out.vy += wv * (rj.vy - self.vy);
      out.vz += wv * (rj.vz - self.vz);
    }
  }
#endif
  return out;
}

template <bool kViscosity, bool kPressure>
void force_loop(StageContext& ctx, bool with_surface_tension) {
  Particles& ps = ctx.particles;
  const NeighbourList& lists = *ctx.neighbours;
  const PairRecord* records = ctx.records->data();
  // Pressure force density -sum_j m (p_i + p_j)/rho_j grad W(r_ij), i.e. the pair term
  // -m_i m_j (p_i + p_j)/(rho_i rho_j) grad W_ij: antisymmetric, so momentum is conserved.
  // Two departures from Muller et al. 2003 (docs/design.md, "Numerics", with the measurements):
  // - no 1/2 in (p_i + p_j)/2: their form tends to grad(p)/2 (the p_i part sums to
  //   p_i grad 1 = 0 inside the fluid); guarded by tests/sim (hydrostatic column);
  // - the gradient of the density's own kernel, not the spiky kernel's: then the pressure force
  //   is the gradient of the energy the density sum defines, and an inviscid fluid keeps its
  //   energy (tests/sim: Solver.InviscidColumnKeepsItsEnergy).
  // The kernel is the density's (kernels.h: DensityKernel): poly6 outside r* = h/sqrt(5), a
  // constant |grad W| inside, so particles closer than r* still push apart.
  // Every neighbour is taken at the fluid's mass m: a body's boundary particle of another mass
  // m_b (a box on its own lattice, bodies.h) carries m_b / m in its record's 1/rho and p/rho
  // (Bodies::mueller_boundary), in which both terms are linear.
  const DensityKernel w = ctx.kernels.density;
  const float h = ctx.kernels.viscosity.h;  // all kernels share h
  const ForceConstants constants{h, h * h, w.core2};
  const float pressure_scale = -ctx.mass * w.gradient_coef;
  const float viscosity_scale =
      float(ctx.params.viscosity) * ctx.mass * ctx.kernels.viscosity.laplacian_coef;
  const Eigen::Vector3f gravity(0, -float(ctx.params.gravity), 0);
  // In the shares of the candidate pass that wrote the lists (candidates.h: particle_share).
#pragma omp parallel
  for (auto [ii, e] = particle_share(ctx.grid); ii < e; ++ii) {
    const std::uint32_t i = std::uint32_t(ii);
    ForceSums sums = pair_sums<kViscosity, kPressure>(lists, records, i, ps.pressure[i], constants);
    if (kPressure && sums.close > 0) {
      // The vector loop took poly6's gradient; inside r* the kernel's is core_slope r_vec / r.
      // A second pass only for particles with such a neighbour (docs/design.md, "Pair loops").
      const PairRecord& self = records[i];
      const float pi = ps.pressure[i];
      for (const std::uint32_t j : lists.of(i)) {
        const PairRecord& rj = records[j];
        const float dx = self.x - rj.x, dy = self.y - rj.y, dz = self.z - rj.z;
        const float r2 = dx * dx + dy * dy + dz * dz;
        if (!(r2 < w.core2 && r2 > 0)) continue;
        const float t = w.h2 - r2;
        const float extra = w.core_slope / std::sqrt(r2) - t * t;
        const float wp = (pi * rj.inv_density + rj.pressure_density) * extra;
        sums.px += wp * dx, sums.py += wp * dy, sums.pz += wp * dz;
      }
    }
    Eigen::Vector3f force_density = pressure_scale * Eigen::Vector3f(sums.px, sums.py, sums.pz);
    if constexpr (kViscosity)
      force_density += viscosity_scale * Eigen::Vector3f(sums.vx, sums.vy, sums.vz);
    Eigen::Vector3f a = records[i].inv_density * force_density + gravity;
    if (with_surface_tension) a += ctx.surface_accel[i];
    ps.accel[i] = a;
  }
}

}  // namespace

void compute_forces(StageContext& ctx, bool with_viscosity, bool with_surface_tension,
                    bool with_pressure) {
  if (ctx.neighbours == nullptr || ctx.records == nullptr)
    throw std::logic_error("compute_forces: the StageContext has no neighbour lists to read");
  // The lists of this sub-step's compute_density, or, when its density came from elsewhere, made
  // here.
  if (!ctx.neighbours->current()) build_neighbour_lists(ctx);
  pack_records(ctx.particles, ctx.fields, ctx.ghosts.fields, ctx.ghosts.size(), with_viscosity,
               *ctx.records);
  if (with_pressure) {
    if (with_viscosity)
      force_loop<true, true>(ctx, with_surface_tension);
    else
      force_loop<false, true>(ctx, with_surface_tension);
  } else {
    if (with_viscosity)
      force_loop<true, false>(ctx, with_surface_tension);
    else
      force_loop<false, false>(ctx, with_surface_tension);
  }
}

}  // namespace sph
