#include "wall_boundary.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace sph {
namespace {

// Sum over the virtual particles for a particle at distances s[0..dims) from the walls on its
// first dims axes (the wall on the negative side, inward normal +axis); the other axes have no
// wall within reach. Returns density / m and the inward push components / m.
std::array<double, 4> virtual_sum(const Kernels& k, double d, int dims, const double* s) {
  const double h = k.poly6.h;
  const int reach = int(std::ceil(h / d)) + 1;
  // 1D offsets o = x_v - x per axis, and whether that coordinate lies beyond the wall. Near a
  // wall the lattice is aligned with the wall (o = -(s + d/2) + k d, beyond for k <= 0);
  // elsewhere with the particle (o = i d).
  std::array<std::vector<std::pair<double, bool>>, 3> axis;
  for (int a = 0; a < 3; ++a)
    for (int i = -reach; i <= reach + 1; ++i) {
      if (a < dims)
        axis[a].push_back({-(s[a] + 0.5 * d) + i * d, i <= 0});
      else if (i <= reach)
        axis[a].push_back({i * d, false});
    }
  std::array<double, 4> out{0, 0, 0, 0};
  const double spiky = -double(k.spiky.gradient_coef);  // 45/(pi h^6)
  for (const auto& [oz, bz] : axis[2])
    for (const auto& [oy, by] : axis[1])
      for (const auto& [ox, bx] : axis[0]) {
        if (!(bx || by || bz)) continue;  // inside the box: a real particle's place
        const double r2 = ox * ox + oy * oy + oz * oz;
        if (r2 >= h * h) continue;
        out[0] += k.poly6.value(float(r2));
        const double r = std::sqrt(r2);
        if (r <= 0) continue;
        // -grad W_spiky(x - x_v) = 45/(pi h^6) (h - r)^2 (x - x_v)/r, and x - x_v = -o.
        const double g = spiky * (h - r) * (h - r) / r;
        const std::array<double, 3> o{ox, oy, oz};
        for (int a = 0; a < dims; ++a) out[1 + a] += g * -o[a];
      }
  return out;
}

// Multilinear interpolation in a table of nodes (samples + 1 per axis).
void interpolate(const std::vector<float>& data, int dims, int samples, const float* u,
                 float* out) {
  const int stride = 1 + dims;
  std::array<int, 3> i0{};
  std::array<float, 3> f{};
  for (int a = 0; a < dims; ++a) {
    i0[a] = std::min(int(u[a]), samples - 1);
    f[a] = u[a] - float(i0[a]);
  }
  for (int c = 0; c < stride; ++c) out[c] = 0;
  for (int corner = 0; corner < (1 << dims); ++corner) {
    float w = 1;
    int index = 0;
    for (int a = dims - 1; a >= 0; --a) {
      const int bit = (corner >> a) & 1;
      w *= bit ? f[a] : 1 - f[a];
      index = index * (samples + 1) + i0[a] + bit;
    }
    for (int c = 0; c < stride; ++c) out[c] += w * data[std::size_t(index) * stride + c];
  }
}

}  // namespace

WallBoundary::WallBoundary(float spacing, float mass, const Kernels& kernels)
    : d_(spacing), h_(kernels.poly6.h), mass_(mass), kernels_(kernels) {
  // Finer sampling where a table has fewer axes; the nodes at s = d/2 fall on samples for the
  // default h = 2d, so the rest state is reproduced exactly there.
  build(face_, 1, 128);
  build(edge_, 2, 32);
  build(corner_, 3, 16);
}

void WallBoundary::build(Table& t, int dims, int samples) const {
  t.dims = dims;
  t.samples = samples;
  const int nodes_per_axis = samples + 1;
  int nodes = 1;
  for (int a = 0; a < dims; ++a) nodes *= nodes_per_axis;
  t.data.assign(std::size_t(nodes) * (1 + dims), 0.0f);
  for (int n = 0; n < nodes; ++n) {
    double s[3];
    int rest = n;
    for (int a = 0; a < dims; ++a) {  // axis 0 fastest, matching interpolate()
      s[a] = double(h_) * (rest % nodes_per_axis) / samples;
      rest /= nodes_per_axis;
    }
    const auto sum = virtual_sum(kernels_, d_, dims, s);
    for (int c = 0; c <= dims; ++c) t.data[std::size_t(n) * (1 + dims) + c] = float(mass_ * sum[c]);
  }
}

WallTerms WallBoundary::evaluate(const Eigen::Vector3f& p, const Eigen::Vector3f& half) const {
  WallTerms out;
  // Per axis: the nearer wall, if within h.
  int axes[3], dims = 0;
  float sign[3], u[3];
  const float scale = face_.samples / h_;
  for (int a = 0; a < 3; ++a) {
    const float lo = p[a] + half[a], hi = half[a] - p[a];
    const float s = std::min(lo, hi);
    if (s >= h_) continue;
    axes[dims] = a;
    sign[dims] = lo <= hi ? 1.0f : -1.0f;
    u[dims] = std::max(s, 0.0f) * scale;  // in face-table samples; rescaled below
    ++dims;
  }
  if (dims == 0) return out;
  const Table& t = dims == 1 ? face_ : dims == 2 ? edge_ : corner_;
  for (int a = 0; a < dims; ++a) u[a] *= float(t.samples) / float(face_.samples);
  float v[4];
  interpolate(t.data, dims, t.samples, u, v);
  out.density = v[0];
  for (int a = 0; a < dims; ++a) out.push[axes[a]] = sign[a] * v[1 + a];
  return out;
}

}  // namespace sph
