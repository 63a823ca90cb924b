#include "bodies.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "wall_ghosts.h"

namespace sph {
namespace {

// Fixed-point passes per sub-step of Müller's boundary density (Bodies::mueller_boundary).
constexpr int kPasses = 2;
// Passes over the dynamic bodies' contacts per sub-step before the last, bottom-up one
// (Bodies::advance).
constexpr int kContactPasses = 4;

// The closest point of triangle abc to p, by the Voronoi regions of its vertices, edges and face
// (Ericson 2005, "Real-Time Collision Detection", Sect. 5.1.5).
Eigen::Vector3f closest_on_triangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                    const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
  const Eigen::Vector3f ab = b - a, ac = c - a, ap = p - a;
  const float d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3f bp = p - b;
  const float d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3f cp = p - c;
  const float d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const float denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// The solid angle triangle abc subtends at the origin (Van Oosterom & Strackee 1983, "The solid
// angle of a plane triangle", IEEE Trans. Biomed. Eng.), signed by its winding.
double solid_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const double la = a.norm(), lb = b.norm(), lc = c.norm();
  const double num = a.dot(b.cross(c));
  const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
  return 2 * std::atan2(num, den);
}

float box_distance(const Eigen::Vector3f& p, const Eigen::Vector3f& half) {
  const Eigen::Vector3f q = p.cwiseAbs() - half;
  return q.cwiseMax(0.0f).norm() + std::min(q.maxCoeff(), 0.0f);
}

}  // namespace

float mesh_signed_distance(const TriangleMesh& mesh, float scale, const Eigen::Vector3f& p) {
  float best = std::numeric_limits<float>::infinity();
  double winding = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f a = scale * mesh.vertices[t[0]], b = scale * mesh.vertices[t[1]],
                          c = scale * mesh.vertices[t[2]];
    best = std::min(best, (closest_on_triangle(p, a, b, c) - p).squaredNorm());
    winding += solid_angle((a - p).cast<double>(), (b - p).cast<double>(), (c - p).cast<double>());
  }
  const float d = std::sqrt(best);
  return winding / (4 * std::numbers::pi) > 0.5 ? -d : d;
}

BodyGeometry::BodyGeometry(const BodyDesc& body, float step) : shape_(body.shape), step_(step) {
  const float s = body.scale;
  switch (body.shape) {
    case BodyShape::box:
      half_ = s * body.half_extents;
      bound_ = half_;
      break;
    case BodyShape::sphere:
      radius_ = s * body.radius;
      bound_ = Eigen::Vector3f::Constant(radius_);
      break;
    case BodyShape::capsule:
      radius_ = s * body.radius;
      half_length_ = s * body.half_length;
      bound_ = {radius_, radius_ + half_length_, radius_};
      break;
    case BodyShape::mesh: {
      Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
      Eigen::Vector3f hi = -lo;
      for (const auto& v : body.mesh->vertices) {
        lo = lo.cwiseMin(s * v);
        hi = hi.cwiseMax(s * v);
      }
      // The mesh need not be centred on its origin: the bound covers it about the origin.
      bound_ = lo.cwiseAbs().cwiseMax(hi.cwiseAbs());
      // The grid covers the mesh and a margin of two grid steps, at most 64 steps an axis.
      const float extent = (hi - lo).maxCoeff();
      step_ = std::max(step, extent / 60.0f);
      origin_ = lo - Eigen::Vector3f::Constant(2 * step_);
      for (int a = 0; a < 3; ++a) dims_[a] = int(std::ceil((hi[a] - lo[a]) / step_)) + 5;
      grid_.resize(std::size_t(dims_.prod()));
      const TriangleMesh& mesh = *body.mesh;
#pragma omp parallel for schedule(dynamic, 1)
      for (int k = 0; k < dims_.z(); ++k)
        for (int j = 0; j < dims_.y(); ++j)
          for (int i = 0; i < dims_.x(); ++i) {
            const Eigen::Vector3f p =
                origin_ + step_ * Eigen::Vector3f(float(i), float(j), float(k));
            grid_[std::size_t(i + dims_.x() * (j + dims_.y() * k))] =
                mesh_signed_distance(mesh, s, p);
          }
      break;
    }
  }
}

float BodyGeometry::distance(const Eigen::Vector3f& p) const {
  switch (shape_) {
    case BodyShape::box:
      return box_distance(p, half_);
    case BodyShape::sphere:
      return p.norm() - radius_;
    case BodyShape::capsule: {
      Eigen::Vector3f q = p;
      q.y() -= std::clamp(p.y(), -half_length_, half_length_);
      return q.norm() - radius_;
    }
    case BodyShape::mesh: {
      // Trilinear on the grid, at the nearest point of the grid box; plus the distance to it.
      const Eigen::Vector3f top = origin_ + step_ * (dims_ - Eigen::Vector3i::Ones()).cast<float>();
      const Eigen::Vector3f inside = p.cwiseMax(origin_).cwiseMin(top);
      const Eigen::Vector3f u = (inside - origin_) / step_;
      int i0[3];
      float f[3];
      for (int a = 0; a < 3; ++a) {
        i0[a] = std::clamp(int(std::floor(u[a])), 0, dims_[a] - 2);
        f[a] = u[a] - float(i0[a]);
      }
      const auto at = [&](int di, int dj, int dk) {
        return grid_[std::size_t(i0[0] + di + dims_.x() * (i0[1] + dj + dims_.y() * (i0[2] + dk)))];
      };
      float value = 0;
      for (int dk = 0; dk < 2; ++dk)
        for (int dj = 0; dj < 2; ++dj)
          for (int di = 0; di < 2; ++di)
            value += (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]) *
                     at(di, dj, dk);
      return value + (p - inside).norm();
    }
  }
  return 0;
}

Eigen::Vector3f BodyGeometry::normal(const Eigen::Vector3f& p) const {
  const float e = shape_ == BodyShape::mesh ? 0.5f * step_ : 1e-3f * bound_.maxCoeff();
  Eigen::Vector3f g;
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3f dp = Eigen::Vector3f::Zero();
    dp[a] = e;
    g[a] = distance(p + dp) - distance(p - dp);
  }
  const float len = g.norm();
  return len > 0 ? Eigen::Vector3f(g / len) : Eigen::Vector3f(0, 1, 0);
}

std::vector<Eigen::Vector3f> body_extreme_points(const BodyDesc& body) {
  const Eigen::Matrix3f r = body.orientation.normalized().toRotationMatrix();
  const float s = body.scale;
  std::vector<Eigen::Vector3f> out;
  const auto put = [&](const Eigen::Vector3f& local) { out.push_back(body.position + r * local); };
  switch (body.shape) {
    case BodyShape::box:
      for (int c = 0; c < 8; ++c)
        put(s * Eigen::Vector3f(c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1)
                    .cwiseProduct(body.half_extents));
      break;
    case BodyShape::sphere:
    case BodyShape::capsule: {
      // The segment's ends (the centre for a sphere) plus the radius along each box axis.
      const float l = body.shape == BodyShape::capsule ? s * body.half_length : 0.0f;
      for (const float end : {-l, l}) {
        const Eigen::Vector3f c = body.position + r * Eigen::Vector3f(0, end, 0);
        for (int a = 0; a < 3; ++a)
          for (const float sign : {-1.0f, 1.0f}) {
            Eigen::Vector3f q = c;
            q[a] += sign * s * body.radius;
            out.push_back(q);
          }
      }
      break;
    }
    case BodyShape::mesh:
      if (body.mesh)
        for (const auto& v : body.mesh->vertices) put(s * v);
      break;
  }
  return out;
}

void Bodies::build(const SceneDesc& scene, const Eigen::Vector3f& cell, float h) {
  bodies_.clear();
  local_.clear();
  body_of_.clear();
  compression_.clear();
  mass_ratio_.clear();
  forces_.clear();
  world_.clear();
  world_velocity_.clear();
  world_mass_.clear();
  placed_.clear();
  entry_force_.clear();
  depth_ = h;
  cell_ = cell;
  half_box_ = 0.5f * scene.box_size;
  next_id_ = 1;
  for (const BodyDesc& body : scene.bodies) add(body);
}

void Bodies::sample_layers(std::size_t b) {
  // Layers one spacing a thick under the surface, k = 0, 1, ... while the layer's middle,
  // (k + 1/2) a deep, is within depth_: the layer between the offset surfaces k a and (k + 1) a
  // deep (the last may be the core: radius 0 inside) is cut into N pieces of about a^3 each, one
  // boundary particle at each piece's centroid weighing the piece's exact volume. A sphere's
  // layer is a spherical shell, N points on a golden spiral at the shell's centroid radius,
  // 3/4 (o^4 - i^4) / (o^3 - i^3) (o, i its outer and inner radii); a capsule's is a
  // cylindrical shell cut into rings about a long, N points a ring at 2/3 (o^3 - i^3) /
  // (o^2 - i^2), and two hemispherical shells. Each layer's spiral is turned by the golden
  // angle from the last so the layers' points do not line up.
  const BodyDesc& desc = bodies_[b].state.desc;
  const float radius = desc.scale * desc.radius;
  const float half_length = desc.shape == BodyShape::capsule ? desc.scale * desc.half_length : 0;
  const double cell_volume = double(cell_.prod());
  const float a = std::cbrt(cell_.prod());
  constexpr double kPi = 3.14159265358979323846;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  const auto push = [&](const Eigen::Vector3f& p, double volume) {
    local_.push_back(p);
    body_of_.push_back(std::uint32_t(b));
    compression_.push_back(0);
    mass_ratio_.push_back(float(volume / cell_volume));
  };
  // n points on the unit sphere's cap z >= z_min (z_min -1: the whole sphere), equal areas each.
  const auto spiral = [&](int n, double z_min, double turn, auto&& emit) {
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - (1.0 - z_min) * (i + 0.5) / n;
      const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
      const double phi = turn + golden * i;
      emit(Eigen::Vector3d(rho * std::cos(phi), z, rho * std::sin(phi)));
    }
  };
  const auto count = [&](double volume) {
    return std::max(1, int(std::lround(volume / a / a / a)));
  };
  for (int k = 0;; ++k) {
    const double outer = double(radius) - double(k) * a;
    if (outer <= 0 || (k + 0.5) * a > double(depth_) + face_tolerance()) break;
    const double inner = std::max(0.0, outer - a);
    const double o3 = outer * outer * outer, i3 = inner * inner * inner;
    const double ball = 0.75 * (o3 * outer - i3 * inner) / (o3 - i3);  // centroid radius
    const double turn = golden * 7.0 * k;
    // The sphere (or the capsule's two ends): hemispheres about y = +-half_length.
    const double shell = 4.0 / 3.0 * kPi * (o3 - i3);
    if (half_length <= 0) {
      const int n = count(shell);
      if (n == 1)
        push(Eigen::Vector3f::Zero(), shell);
      else
        spiral(n, -1.0, turn,
               [&](const Eigen::Vector3d& u) { push((ball * u).cast<float>(), shell / n); });
    } else {
      const int n = count(0.5 * shell);
      for (const float side : {1.0f, -1.0f}) {
        const Eigen::Vector3f end(0, side * half_length, 0);
        // One piece: at the hemispherical shell's centroid on the axis, 3/8 (o^4 - i^4) /
        // (o^3 - i^3) beyond the end.
        if (n == 1)
          push(end + Eigen::Vector3f(0, side * float(0.5 * ball), 0), 0.5 * shell);
        else
          spiral(n, 0.0, turn, [&](const Eigen::Vector3d& u) {
            const Eigen::Vector3d q = ball * u;
            push(end + Eigen::Vector3f(float(q.x()), side * float(q.y()), float(q.z())),
                 0.5 * shell / n);
          });
      }
      // The cylinder between the ends: rings about a long.
      const int rings = std::max(1, int(std::lround(2 * half_length / a)));
      const double length = 2.0 * half_length / rings;
      const double ring = kPi * (outer * outer - inner * inner) * length;
      const double rc = 2.0 / 3.0 * (o3 - i3) / (outer * outer - inner * inner);
      const int m = count(ring);
      for (int j = 0; j < rings; ++j) {
        const float y = -half_length + float((j + 0.5) * length);
        for (int i = 0; i < m; ++i) {
          const double phi = turn + 2 * kPi * (i + 0.5 * (j % 2)) / m;
          const double r = m == 1 ? 0.0 : rc;
          push(Eigen::Vector3f(float(r * std::cos(phi)), y, float(r * std::sin(phi))), ring / m);
        }
      }
    }
  }
}

void Bodies::sample(std::size_t b) {
  const BodyGeometry& g = bodies_[b].geometry;
  const BodyShape shape = bodies_[b].state.desc.shape;
  if (shape == BodyShape::sphere || shape == BodyShape::capsule) {
    sample_layers(b);
    return;
  }
  const bool box = shape == BodyShape::box;
  // The body's own lattice, in its own frame: points p_i = offset + i a (i integer) whose cells
  // have their centre inside the shape (or on its surface), no deeper than depth_ below it.
  //  - A box: per axis n_a = max(1, round(2 half_a / cell_a)) cells of a_a = 2 half_a / n_a
  //    tile it exactly, centred on it: the outer layer lies a_a / 2 inside every face, so the
  //    boundary's mass ends at the true face wherever the fluid's lattice falls.
  //  - A mesh: the fluid's spacings, a = cell_, offset as the fluid's lattice lies at the body's
  //    position when it is added, each cell the surface cuts kept for its part inside: one
  //    particle at that part's centroid weighing its volume (4 x 4 x 4 sub-cells), so the mass
  //    ends at the surface (kept whole or left out by its centre, a cut cell moved a fixed
  //    octahedron's weight in water to 0.92-0.99 and a turned cube's to 0.77-1.33 with the
  //    lattice's offset: SubmergedBody.*). A sphere or
  //    capsule is sampled in layers that follow its surface instead (sample_layers): on the
  //    fluid's lattice, whose every offset a curved surface cuts, the volume it displaced swung
  //    with the lattice's offset, 0.985-1.087 of a sphere's and 0.971-1.074 of a capsule's
  //    weight in water under DFSPH (SubmergedBody.*), and a lattice centred on a sphere of
  //    radius 2.5 a put 24 points 0.02 a inside its surface, where the projection (enforce) puts
  //    the fluid, and drove the dragged sphere's flow wild
  //    (BodyMoves.KinematicSphereDraggedFastThroughThePool; docs/design.md, "Solid bodies").
  // Each boundary particle weighs the fluid's mass per volume times its cell's volume:
  // m_b = (m / (cell_x cell_y cell_z)) a_x a_y a_z, rho0 a_x a_y a_z with the fluid's calibrated
  // rest density (fluid_fill.h: calibrated_mass).
  Eigen::Vector3f a = cell_, offset;
  if (box) {
    for (int axis = 0; axis < 3; ++axis) {
      const float n = float(std::max(1, int(std::lround(2 * g.bound()[axis] / cell_[axis]))));
      a[axis] = 2 * g.bound()[axis] / n;
      offset[axis] = -g.bound()[axis] + 0.5f * a[axis];  // the first cell's centre
    }
  } else {
    offset = -half_box_ - bodies_[b].state.position + 0.5f * cell_;
  }
  const float mass_ratio = a.prod() / cell_.prod();
  // A cell whose centre is farther than half its diagonal from a mesh's surface is not cut by it.
  const float reach = 0.5f * a.norm();
  constexpr int kCut = 4;
  constexpr float kCut3 = float(kCut * kCut * kCut);
  const float sub = std::cbrt(a.prod()) / kCut;
  Eigen::Vector3i first, last;
  for (int axis = 0; axis < 3; ++axis) {
    first[axis] = int(std::floor((-g.bound()[axis] - offset[axis]) / a[axis]));
    last[axis] = int(std::ceil((g.bound()[axis] - offset[axis]) / a[axis]));
  }
  for (int k = first.z(); k <= last.z(); ++k)
    for (int j = first.y(); j <= last.y(); ++j)
      for (int i = first.x(); i <= last.x(); ++i) {
        const Eigen::Vector3f p =
            offset + a.cwiseProduct(Eigen::Vector3f(float(i), float(j), float(k)));
        const float s = g.distance(p);
        if (s < -depth_) continue;
        const auto push = [&](const Eigen::Vector3f& at, float ratio) {
          local_.push_back(at);
          body_of_.push_back(std::uint32_t(b));
          compression_.push_back(0);
          mass_ratio_.push_back(ratio);
        };
        if (box || s < -reach) {
          // A box's cell (on the surface counts as inside, as for the fluid:
          // remove_fluid_inside), or a mesh's cell wholly inside.
          if (s < face_tolerance()) push(p, mass_ratio);
          continue;
        }
        if (s >= reach) continue;
        // A mesh's cell the surface cuts: its part inside, summed over 4 x 4 x 4 sub-cells, each
        // inside by clamp(1/2 - distance / its size, 0, 1) (exact for a face parallel to the
        // lattice, which whole sub-cells would count in quarters of a cell), with one particle at
        // that part's centroid weighing its volume.
        float inside = 0;
        int count = 0;  // the sub-cells whose centre is inside: the part's centroid
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        for (int w = 0; w < kCut; ++w)
          for (int v = 0; v < kCut; ++v)
            for (int u = 0; u < kCut; ++u) {
              const Eigen::Vector3f q =
                  p + a.cwiseProduct(Eigen::Vector3f(float(u), float(v), float(w)) / kCut -
                                     Eigen::Vector3f::Constant(0.5f * (kCut - 1) / kCut));
              const float sd = g.distance(q);
              inside += std::clamp(0.5f - sd / sub, 0.0f, 1.0f);
              if (sd < 0) {
                ++count;
                sum += q;
              }
            }
        if (count > 0) push(sum / float(count), mass_ratio * inside / kCut3);
      }
}

namespace {

// The ghost slots holding body entries, in slot order.
std::vector<std::uint32_t> body_slots(const WallGhosts& gh) {
  std::vector<std::uint32_t> out;
  for (std::size_t s = 0; s < gh.size(); ++s)
    if (gh.source[s] & WallGhosts::kBodyEntry) out.push_back(std::uint32_t(s));
  return out;
}

// Calls visit(j, x_b - x_j, r^2) for every fluid particle j within h of x_b.
template <class Visit>
void fluid_near(const StageContext& ctx, const Eigen::Vector3f& xb, float h2, Visit&& visit) {
  const FluidFields& f = ctx.fields;
  std::array<IndexRange, 9> ranges;
  const int count = ctx.grid.neighbour_ranges(int(ctx.grid.cell_of(xb)), ranges);
  for (int r = 0; r < count; ++r)
    for (std::uint32_t j = ranges[r].begin; j < ranges[r].end; ++j) {
      const Eigen::Vector3f d = xb - Eigen::Vector3f(f.x[j], f.y[j], f.z[j]);
      const float r2 = d.squaredNorm();
      if (r2 < h2) visit(j, d, r2);
    }
}

}  // namespace

Bodies::MassProperties Bodies::mass_properties(const BodyDesc& body) {
  MassProperties out;
  const double s = body.scale;
  const double pi = std::numbers::pi;
  switch (body.shape) {
    case BodyShape::box: {
      const Eigen::Vector3d h = s * body.half_extents.cast<double>();
      out.volume = 8 * h.prod();
      out.inertia.diagonal() =
          out.volume / 3 *
          Eigen::Vector3d(h.y() * h.y() + h.z() * h.z(), h.x() * h.x() + h.z() * h.z(),
                          h.x() * h.x() + h.y() * h.y());
      break;
    }
    case BodyShape::sphere: {
      const double r = s * body.radius;
      out.volume = 4.0 / 3.0 * pi * r * r * r;
      out.inertia.diagonal().setConstant(0.4 * out.volume * r * r);
      break;
    }
    case BodyShape::capsule: {
      // A cylinder of length 2L along y and two hemispheres: each hemisphere's inertia about
      // its own centre of mass (3r/8 from its flat face) is 83/320 m r^2 across the axis.
      const double r = s * body.radius, l = s * body.half_length;
      const double cylinder = pi * r * r * 2 * l, spheres = 4.0 / 3.0 * pi * r * r * r;
      out.volume = cylinder + spheres;
      const double axial = cylinder * r * r / 2 + spheres * 0.4 * r * r;
      const double across = cylinder * (r * r / 4 + l * l / 3) +
                            spheres * (83.0 / 320.0 * r * r + (l + 3 * r / 8) * (l + 3 * r / 8));
      out.inertia.diagonal() = Eigen::Vector3d(across, axial, across);
      break;
    }
    case BodyShape::mesh: {
      // Each triangle (a, b, c) and the origin span a signed tetrahedron of volume
      // a.(b x c) / 6, centroid (a + b + c) / 4 and second moment (v / 20) (a a^T + b b^T + c c^T
      // + (a + b + c)(a + b + c)^T); the sums over a closed outward mesh are the solid's.
      Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
      Eigen::Vector3d first = Eigen::Vector3d::Zero();
      for (const auto& t : body.mesh->triangles) {
        const Eigen::Vector3d a = s * body.mesh->vertices[t[0]].cast<double>(),
                              b = s * body.mesh->vertices[t[1]].cast<double>(),
                              c = s * body.mesh->vertices[t[2]].cast<double>();
        const double v = a.dot(b.cross(c)) / 6;
        const Eigen::Vector3d sum = a + b + c;
        out.volume += v;
        first += v * sum / 4;
        second +=
            v / 20 *
            (a * a.transpose() + b * b.transpose() + c * c.transpose() + sum * sum.transpose());
      }
      out.centre = first / out.volume;
      // About the centre of mass: C - V c c^T; the inertia tensor is tr(C) 1 - C.
      const Eigen::Matrix3d c = second - out.volume * out.centre * out.centre.transpose();
      out.inertia = c.trace() * Eigen::Matrix3d::Identity() - c;
      break;
    }
  }
  return out;
}

void Bodies::apply_impulses(const Container& box) {
  const Eigen::Matrix3f box_from_world = box.orientation.toRotationMatrix().transpose();
  for (Body& body : bodies_) {
    if (body.state.desc.kind != BodyKind::dynamic || body.impulse.isZero(0)) continue;
    const Eigen::Vector3f j = fluid_mass_ * (box_from_world * body.impulse);
    const Eigen::Vector3f arm = body.pose.rotation * body.centre;  // origin to centre of mass
    const Eigen::Vector3f about_centre =
        fluid_mass_ * (box_from_world * body.angular_impulse) - arm.cross(j);
    const Eigen::Matrix3f r = body.pose.rotation;
    const Eigen::Vector3f dw = r * body.inverse_inertia * r.transpose() * about_centre;
    body.state.velocity += j / body.mass - dw.cross(arm);
    body.state.angular_velocity += dw;
    body.impulse.setZero();
    body.angular_impulse.setZero();
  }
}

void Bodies::set_pose_from_state(Body& body) {
  body.pose = {body.state.orientation.toRotationMatrix(), body.state.position};
}

void Bodies::friction_velocities(StageContext& ctx, float slip) {
  FluidFields& g = ctx.ghosts.fields;
  const Particles& ps = ctx.particles;
  const DensityKernel w = ctx.kernels.density;
  const float tangential = 2 * slip - 1;
  const std::vector<std::uint32_t> slots = body_slots(ctx.ghosts);
  const std::ptrdiff_t count = std::ptrdiff_t(slots.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t q = 0; q < count; ++q) {
    const std::uint32_t sl = slots[std::size_t(q)];
    const std::uint32_t e = ctx.ghosts.source[sl] & ~WallGhosts::kBodyEntry;
    const Eigen::Vector3f vb = world_velocity_[e];
    float sum_w = 0;
    Eigen::Vector3f sum_v = Eigen::Vector3f::Zero();
    fluid_near(ctx, Eigen::Vector3f(g.x[sl], g.y[sl], g.z[sl]), w.h2,
               [&](std::uint32_t j, const Eigen::Vector3f&, float r2) {
                 const float wj = w.value(r2);
                 sum_w += wj;
                 sum_v += wj * ps.velocity[j];
               });
    Eigen::Vector3f v = vb;
    if (sum_w > 0) {
      const std::uint32_t k = placed_[e];
      const Body& body = bodies_[body_of_[k]];
      const Eigen::Vector3f n =
          world_from_box_ * (body.pose.rotation * body.geometry.normal(local_[k]));
      const Eigen::Vector3f u = sum_v / sum_w - vb;
      v = vb + tangential * (u - u.dot(n) * n);
    }
    g.vx[sl] = v.x();
    g.vy[sl] = v.y();
    g.vz[sl] = v.z();
  }
}

void Bodies::body_velocities(StageContext& ctx) const {
  FluidFields& g = ctx.ghosts.fields;
  for (std::size_t sl = 0; sl < ctx.ghosts.size(); ++sl) {
    const std::uint32_t source = ctx.ghosts.source[sl];
    if (!(source & WallGhosts::kBodyEntry)) continue;
    const Eigen::Vector3f& v = world_velocity_[source & ~WallGhosts::kBodyEntry];
    g.vx[sl] = v.x();
    g.vy[sl] = v.y();
    g.vz[sl] = v.z();
  }
}

void Bodies::viscous_forces(StageContext& ctx) {
  if (!(ctx.params.viscosity > 0)) return;
  const WallGhosts& gh = ctx.ghosts;
  const FluidFields& g = gh.fields;
  const Particles& ps = ctx.particles;
  const float m = ctx.mass;
  const float h = ctx.kernels.viscosity.h;
  // force_stage.cpp: fluid i takes m visc m_b lap_coef (h - r) (v_b - v_i) / (rho_i rho_b) from
  // the boundary particle b (its inv_density carries m_b / m: mueller_boundary, dfsph_boundary);
  // the body takes the opposite.
  const float scale = float(ctx.params.viscosity) * m * m * ctx.kernels.viscosity.laplacian_coef;
  const std::vector<std::uint32_t> slots = body_slots(gh);
  const std::ptrdiff_t count = std::ptrdiff_t(slots.size());
  std::vector<Eigen::Vector3f> slot_force(world_.size(), Eigen::Vector3f::Zero());
  const FluidFields& f = ctx.fields;
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t q = 0; q < count; ++q) {
    const std::uint32_t sl = slots[std::size_t(q)];
    const Eigen::Vector3f vb(g.vx[sl], g.vy[sl], g.vz[sl]);
    const float inv_rho_b = g.inv_density[sl];
    Eigen::Vector3f force = Eigen::Vector3f::Zero();
    fluid_near(ctx, Eigen::Vector3f(g.x[sl], g.y[sl], g.z[sl]), h * h,
               [&](std::uint32_t j, const Eigen::Vector3f&, float r2) {
                 force -= (scale * (h - std::sqrt(r2)) * f.inv_density[j] * inv_rho_b) *
                          (vb - ps.velocity[j]);
               });
    slot_force[gh.source[sl] & ~WallGhosts::kBodyEntry] = force;
  }
  for (std::size_t e = 0; e < world_.size(); ++e) add_force(std::uint32_t(e), slot_force[e]);
}

void Bodies::advance(float dt, const Container& before, const Container& after, float gravity) {
  const Eigen::Matrix3f rb = before.orientation.toRotationMatrix();
  const Eigen::Matrix3f ra_t = after.orientation.toRotationMatrix().transpose();
  const Eigen::Vector3f omega = before.angular_velocity;
  const Eigen::Vector3f g(0, -gravity, 0);
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    Body& body = bodies_[b];
    BodyState& s = body.state;
    if (s.desc.kind == BodyKind::kinematic) {
      if (s.velocity.isZero(0) && s.angular_velocity.isZero(0)) continue;
      s.position += dt * s.velocity;
      const float turn = s.angular_velocity.norm() * dt;
      if (turn > 0)
        s.orientation =
            (Eigen::Quaternionf(Eigen::AngleAxisf(turn, s.angular_velocity.normalized())) *
             s.orientation)
                .normalized();
      // The walls: the extreme points' overshoot, per axis and side, taken back.
      BodyDesc at = s.desc;
      at.position = s.position;
      at.orientation = s.orientation;
      Eigen::Vector3f over = Eigen::Vector3f::Zero(), under = Eigen::Vector3f::Zero();
      const Eigen::Vector3f limit = half_box_ - Eigen::Vector3f::Constant(after.margin);
      for (const Eigen::Vector3f& p : body_extreme_points(at)) {
        over = over.cwiseMax(p - limit);
        under = under.cwiseMax(-limit - p);
      }
      for (int a = 0; a < 3; ++a) {
        if (over[a] > 0) {
          s.position[a] -= over[a];
          if (s.velocity[a] > 0) s.velocity[a] = -s.velocity[a];
        } else if (under[a] > 0) {
          s.position[a] += under[a];
          if (s.velocity[a] < 0) s.velocity[a] = -s.velocity[a];
        }
      }
      set_pose_from_state(body);
      continue;
    }
    if (s.desc.kind != BodyKind::dynamic) continue;
    // Into the world frame of the sub-step: the centre of mass, its velocity, the rotation.
    const Eigen::Matrix3f r = body.pose.rotation;
    const Eigen::Vector3f arm = r * body.centre;  // origin to centre of mass, box frame
    Eigen::Vector3f x = rb * (s.position + arm);
    Eigen::Vector3f v = rb * (s.velocity + s.angular_velocity.cross(arm)) + omega.cross(x);
    Eigen::Vector3f w = rb * s.angular_velocity + omega;
    Eigen::Quaternionf q = before.orientation * s.orientation;
    const Eigen::Vector3f origin = rb * s.position;
    // The fluid's force and torque (about the body's origin: moved to the centre of mass), with
    // the projection's impulses as a force over the sub-step.
    const Eigen::Vector3f force = forces_[b].force;
    const Eigen::Vector3f torque = forces_[b].torque - (x - origin).cross(force);
    const Eigen::Matrix3f rw = q.toRotationMatrix();
    const Eigen::Matrix3f inertia = rw * body.inertia * rw.transpose();
    const Eigen::Matrix3f inverse = rw * body.inverse_inertia * rw.transpose();
    const Eigen::Vector3f accel = force / body.mass + g;
    v += dt * accel;
    w += dt * (inverse * (torque - w.cross(inertia * w)));
    x += dt * v;
    const float turn = w.norm() * dt;
    if (turn > 0)
      q = (Eigen::Quaternionf(Eigen::AngleAxisf(turn, w.normalized())) * q).normalized();
    // Back into the box frame at the new angle.
    const Eigen::Matrix3f ra = ra_t.transpose();
    s.orientation = (after.orientation.conjugate() * q).normalized();
    const Eigen::Vector3f arm_after = s.orientation.toRotationMatrix() * body.centre;
    s.angular_velocity = ra_t * (w - after.angular_velocity);
    s.velocity = ra_t * (v - after.angular_velocity.cross(x)) - s.angular_velocity.cross(arm_after);
    s.position = ra_t * x - arm_after;
    body.accel = ra.transpose() * accel;
    set_pose_from_state(body);
  }
  // The contacts once every body has moved. Positions: passes over all of them (Gauss-Seidel),
  // each body against the walls and every other, so that one body's push on another (a box on a
  // box on the floor pushes the lower one into the floor) is taken up by the next pass; then a
  // last pass from the lowest body up in which each treats the dynamic bodies below it as fixed
  // (shock propagation: Guendelman, Bridson & Fedkiw 2003, "Nonconvex rigid bodies with
  // stacking", ACM Trans. Graph. 22(3)). Velocities: contact_velocities() over every touching
  // pair at once (BodyContact.TwoDynamicBoxesStackOnTheFloorAndRest,
  // BodyContact.OffCentreStackComesToRest).
  std::vector<std::size_t> order;
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    if (bodies_[b].state.desc.kind == BodyKind::dynamic) order.push_back(b);
  if (order.empty()) return;
  for (int pass = 0; pass < kContactPasses; ++pass)
    for (const std::size_t b : order) separate(b, {});
  // Heights along the world's up (gravity's -y) in the box frame at the new angle.
  const Eigen::Vector3f up = ra_t * Eigen::Vector3f(0, 1, 0);
  const auto height = [&](std::size_t b) {
    return up.dot(bodies_[b].pose.position + bodies_[b].pose.rotation * bodies_[b].centre);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return height(a) < height(b); });
  std::vector<char> fixed(bodies_.size(), 0);
  for (const std::size_t b : order) {
    separate(b, fixed);
    fixed[b] = 1;
  }
  contact_velocities(dt, gravity, after.restitution);
}

namespace {

// The friction coefficient of the bodies' contacts (Coulomb), against the walls and each other.
constexpr float kContactFriction = 0.4f;
// Iterations of the contacts' sequential impulses per sub-step (Bodies::contact_velocities).
constexpr int kContactIterations = 40;
// ContactPoint::other of a contact with a wall.
constexpr std::uint32_t kNoBody = 0xffffffffu;

struct Penetration {
  float depth = 0;                  // the deepest point's, m
  Eigen::Vector3f normal{0, 0, 0};  // out of the other shape at the deepest point
  int count = 0;
};

// One contact point of a pair: a surface point of one body on or near the other (or a wall).
struct ContactPoint {
  std::uint32_t body = 0, other = kNoBody;  // other: a body, or kNoBody for a wall
  std::uint64_t key = 0;
  Eigen::Vector3f point{0, 0, 0};   // box frame
  Eigen::Vector3f normal{0, 0, 0};  // pushes `body` out of `other`
  float gap = 0;                    // > 0 apart, < 0 inside, m
  float target = 0;                 // the least normal relative velocity after the solve, m/s
  float mass_normal = 0;            // 1 / (n . K n), K the pair's inverse mass at the point
  float normal_impulse = 0;
  Eigen::Vector3f tangent_impulse{0, 0, 0};
};

}  // namespace

void Bodies::separate(std::size_t b, std::span<const char> fixed) {
  Body& body = bodies_[b];
  BodyState& s = body.state;
  const auto resolve = [&](Body* other, const Penetration& pen) {
    // Body (and other, by the inverse masses) moved apart to touching. A dynamic other counts as
    // fixed where `fixed` says so (the bottom-up pass).
    const bool other_dynamic = other && other->state.desc.kind == BodyKind::dynamic &&
                               !(std::size_t(other - bodies_.data()) < fixed.size() &&
                                 fixed[std::size_t(other - bodies_.data())]);
    const float share = other_dynamic ? other->mass / (body.mass + other->mass) : 1.0f;
    s.position += share * pen.depth * pen.normal;
    set_pose_from_state(body);
    if (other_dynamic) {
      other->state.position -= (1 - share) * pen.depth * pen.normal;
      set_pose_from_state(*other);
    }
  };
  // The walls: per wall, the body's points beyond it.
  for (int a = 0; a < 3; ++a)
    for (const float side : {-1.0f, 1.0f}) {
      Penetration pen;
      for (const Eigen::Vector3f& local : body.surface) {
        const Eigen::Vector3f p = body.pose.position + body.pose.rotation * local;
        const float depth = side * p[a] - half_box_[a];
        if (depth <= 0) continue;
        pen.depth = std::max(pen.depth, depth);
        ++pen.count;
      }
      if (pen.count == 0) continue;
      pen.normal.setZero();
      pen.normal[a] = -side;
      resolve(nullptr, pen);
    }
  // The other bodies: this body's surface points inside the other, and (for a dynamic other,
  // whose turn may not come) the other's inside this one.
  for (std::size_t o = 0; o < bodies_.size(); ++o) {
    if (o == b) continue;
    // The bottom-up pass: a dynamic body above this one meets it on its own turn.
    if (!fixed.empty() && bodies_[o].state.desc.kind == BodyKind::dynamic && !fixed[o]) continue;
    Body& other = bodies_[o];
    if ((body.pose.position - other.pose.position).norm() >
        body.geometry.bound().norm() + other.geometry.bound().norm())
      continue;
    const auto inside = [&](const Body& from, const Body& into) {
      Penetration pen;
      for (const Eigen::Vector3f& local : from.surface) {
        const Eigen::Vector3f p = from.pose.position + from.pose.rotation * local;
        const Eigen::Vector3f l = into.pose.rotation.transpose() * (p - into.pose.position);
        if ((l.cwiseAbs().array() > into.geometry.bound().array()).any()) continue;
        const float sd = into.geometry.distance(l);
        if (sd >= 0) continue;
        if (-sd > pen.depth) {
          pen.depth = -sd;
          pen.normal = into.pose.rotation * into.geometry.normal(l);
        }
        ++pen.count;
      }
      return pen;
    };
    Penetration pen = inside(body, other);
    if (other.state.desc.kind == BodyKind::dynamic) {
      Penetration back = inside(other, body);
      if (back.count > 0 && back.depth > pen.depth) {
        back.normal = -back.normal;
        pen = back;
      }
    }
    if (pen.count > 0) resolve(&other, pen);
  }
}

void Bodies::contact_velocities(float dt, float gravity, float restitution) {
  // A point this close to the other shape (or nearer, or inside) is in contact: a fiftieth of the
  // fluid's spacing, and at least four times what gravity moves a resting body in a sub-step,
  // g dt^2, so that a body at rest keeps its contacts from step to step.
  const float skin = std::max(0.02f * cell_.minCoeff(), 4 * gravity * dt * dt);
  // Normal velocity below this counts as resting: no bounce (gravity adds g dt each sub-step).
  const float resting = 4 * gravity * dt;
  const auto centre_of = [](const Body& x) {
    return Eigen::Vector3f(x.pose.position + x.pose.rotation * x.centre);
  };
  const auto inverse_inertia_box = [](const Body& x) {
    const Eigen::Matrix3f r = x.pose.rotation;
    return Eigen::Matrix3f(r * x.inverse_inertia * r.transpose());
  };
  const auto velocity_at = [&](const Body& x, const Eigen::Vector3f& c) {
    return Eigen::Vector3f(x.state.velocity + x.state.angular_velocity.cross(c - x.pose.position));
  };
  const auto dynamic = [&](std::uint32_t i) {
    return i != kNoBody && bodies_[i].state.desc.kind == BodyKind::dynamic;
  };
  // The impulse p at the box-frame point c on body x.
  const auto push = [&](Body& x, const Eigen::Vector3f& c, const Eigen::Vector3f& p) {
    const Eigen::Vector3f centre = centre_of(x);
    const Eigen::Vector3f dw = inverse_inertia_box(x) * (c - centre).cross(p);
    // The origin's velocity: v_origin = v_centre + w x (origin - centre).
    x.state.velocity += p / x.mass + dw.cross(x.pose.position - centre);
    x.state.angular_velocity += dw;
  };
  const auto relative_velocity = [&](const ContactPoint& k) {
    Eigen::Vector3f u = velocity_at(bodies_[k.body], k.point);
    if (k.other != kNoBody) u -= velocity_at(bodies_[k.other], k.point);
    return u;
  };
  // dir . K dir: the pair's inverse mass at the point along dir.
  const auto inverse_mass = [&](const ContactPoint& k, const Eigen::Vector3f& dir) {
    float out = 0;
    for (const std::uint32_t i : {k.body, k.other}) {
      if (!dynamic(i)) continue;
      const Body& x = bodies_[i];
      const Eigen::Vector3f rc = (k.point - centre_of(x)).cross(dir);
      out += 1 / x.mass + rc.dot(inverse_inertia_box(x) * rc);
    }
    return out;
  };
  const auto apply = [&](const ContactPoint& k, const Eigen::Vector3f& p) {
    push(bodies_[k.body], k.point, p);
    if (dynamic(k.other)) push(bodies_[k.other], k.point, -p);
  };

  // The contact points. Per touching pair, of the candidates within the skin (this body's surface
  // points near the other and the other's near this one): the deepest, and the farthest along
  // eight directions in the plane across its normal, the corners of the support polygon (a load
  // off its centre needs them: one impulse at the points' centroid cannot hold it).
  std::vector<ContactPoint> points;
  struct Candidate {
    std::uint32_t index;
    Eigen::Vector3f point, normal;
    float gap;
  };
  std::vector<Candidate> candidates;
  const auto add_pair = [&](std::uint32_t body, std::uint32_t other, std::uint64_t code) {
    if (candidates.empty()) return;
    // One normal for the pair: of the candidates' normals, the one nearest their mean weighted by
    // depth within the skin. On an edge or a corner of either shape the distance's gradient turns
    // sideways (a face's points just beyond the edge of a box standing on it, the box's corners
    // on it), and after separate() many points touch at depth 0, so the deepest alone may be such
    // a point; points whose normal is off the pair's are left out.
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    for (const Candidate& c : candidates) mean += (skin - c.gap) * c.normal;
    std::size_t deepest = 0;
    for (std::size_t c = 1; c < candidates.size(); ++c)
      if (candidates[c].normal.dot(mean) >
              candidates[deepest].normal.dot(mean) + 1e-4f * mean.norm() ||
          (candidates[c].normal.dot(mean) >=
               candidates[deepest].normal.dot(mean) - 1e-4f * mean.norm() &&
           candidates[c].gap < candidates[deepest].gap))
        deepest = c;
    const Eigen::Vector3f n = candidates[deepest].normal;
    const Eigen::Vector3f t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    const auto aligned = [&](std::size_t c) { return candidates[c].normal.dot(n) > 0.7f; };
    std::vector<std::size_t> chosen{deepest};
    for (int k = 0; k < 8; ++k) {
      const float angle = float(k) * float(std::numbers::pi) / 4;
      const Eigen::Vector3f dir = std::cos(angle) * t1 + std::sin(angle) * t2;
      std::size_t best = deepest;
      for (std::size_t c = 0; c < candidates.size(); ++c)
        if (aligned(c) && candidates[c].point.dot(dir) > candidates[best].point.dot(dir) + 1e-7f)
          best = c;
      if (std::find(chosen.begin(), chosen.end(), best) == chosen.end()) chosen.push_back(best);
    }
    for (const std::size_t c : chosen) {
      ContactPoint k;
      k.body = body;
      k.other = other;
      k.key = (code << 24) | (candidates[c].index & 0xffffffu);
      k.point = candidates[c].point;
      k.normal = n;
      k.gap = candidates[c].gap;
      points.push_back(k);
    }
    candidates.clear();
  };
  const std::uint32_t count = std::uint32_t(bodies_.size());
  // A pair's key: the bodies' ids (never reused; a wall as 2^20 - 1 - its number), above the
  // surface point's index, so that the warm start finds the same point.
  const auto code_of = [&](std::uint32_t body, std::uint64_t other) {
    return (std::uint64_t(bodies_[body].state.id & 0xfffffu) << 20) | (other & 0xfffffu);
  };
  for (std::uint32_t b = 0; b < count; ++b) {
    const Body& body = bodies_[b];
    if (body.state.desc.kind != BodyKind::dynamic) continue;
    for (int a = 0; a < 3; ++a)
      for (const float side : {-1.0f, 1.0f}) {
        for (std::size_t q = 0; q < body.surface.size(); ++q) {
          const Eigen::Vector3f p = body.pose.position + body.pose.rotation * body.surface[q];
          const float gap = half_box_[a] - side * p[a];
          if (gap >= skin) continue;
          Eigen::Vector3f n = Eigen::Vector3f::Zero();
          n[a] = -side;
          candidates.push_back({std::uint32_t(q), p, n, gap});
        }
        add_pair(b, kNoBody, code_of(b, 0xfffffu - std::uint64_t(2 * a + (side > 0))));
      }
    for (std::uint32_t o = 0; o < count; ++o) {
      if (o == b) continue;
      const Body& other = bodies_[o];
      // A pair of dynamic bodies once, from the first of them.
      if (other.state.desc.kind == BodyKind::dynamic && o < b) continue;
      if ((body.pose.position - other.pose.position).norm() >
          body.geometry.bound().norm() + other.geometry.bound().norm() + skin)
        continue;
      // from's surface points near into; sign: +1 when from is `body` (then the point's index
      // as it is, else above 2^23).
      const auto near = [&](const Body& from, const Body& into, float sign) {
        const std::uint32_t offset = sign > 0 ? 0u : 1u << 23;
        for (std::size_t q = 0; q < from.surface.size(); ++q) {
          const Eigen::Vector3f p = from.pose.position + from.pose.rotation * from.surface[q];
          const Eigen::Vector3f l = into.pose.rotation.transpose() * (p - into.pose.position);
          if ((l.cwiseAbs().array() > into.geometry.bound().array() + skin).any()) continue;
          const float sd = into.geometry.distance(l);
          if (sd >= skin) continue;
          candidates.push_back({std::uint32_t(q) + offset, p,
                                sign * (into.pose.rotation * into.geometry.normal(l)), sd});
        }
      };
      near(body, other, 1.0f);
      near(other, body, -1.0f);
      add_pair(b, o, code_of(b, bodies_[o].state.id));
    }
  }
  if (points.empty()) {
    contact_impulses_.clear();
    return;
  }
  // Targets and warm starts. An impact's impulses are no guess for the next sub-step (the floor's
  // push under a stack that a box falls onto would throw the stack up): the impulses are kept only
  // from a sub-step in which no point met faster than the resting speed.
  bool impact = false;
  for (ContactPoint& k : points) {
    const float un = relative_velocity(k).dot(k.normal);
    const float mass = inverse_mass(k, k.normal);
    k.mass_normal = mass > 0 ? 1 / mass : 0;
    // A point apart may approach by its gap within the sub-step (speculative contact); one that
    // meets this sub-step faster than the resting speed rebounds with the restitution.
    k.target = k.gap > 0 ? -k.gap / dt : 0.0f;
    if (-un > resting && -un * dt >= k.gap) {
      k.target = std::max(k.target, -restitution * un);
      impact = true;
    }
    const auto it =
        std::lower_bound(contact_impulses_.begin(), contact_impulses_.end(), k.key,
                         [](const ContactImpulse& c, std::uint64_t key) { return c.key < key; });
    if (it != contact_impulses_.end() && it->key == k.key) {
      k.normal_impulse = it->normal;
      k.tangent_impulse = it->tangent - it->tangent.dot(k.normal) * k.normal;
      apply(k, k.normal_impulse * k.normal + k.tangent_impulse);
    }
  }
  for (int iteration = 0; iteration < kContactIterations; ++iteration)
    for (ContactPoint& k : points) {
      if (k.mass_normal == 0) continue;
      // Normal: the accumulated impulse never pulls (>= 0).
      const float un = relative_velocity(k).dot(k.normal);
      const float next = std::max(k.normal_impulse + (k.target - un) * k.mass_normal, 0.0f);
      apply(k, (next - k.normal_impulse) * k.normal);
      k.normal_impulse = next;
      // Friction: the accumulated tangential impulse within mu times the normal one.
      Eigen::Vector3f ut = relative_velocity(k);
      ut -= ut.dot(k.normal) * k.normal;
      const float speed = ut.norm();
      Eigen::Vector3f tangent = k.tangent_impulse;
      if (speed > 1e-9f) {
        const Eigen::Vector3f t = ut / speed;
        const float mass_t = inverse_mass(k, t);
        if (mass_t > 0) tangent -= (speed / mass_t) * t;
      }
      const float limit = kContactFriction * k.normal_impulse;
      if (tangent.norm() > limit) tangent *= limit / tangent.norm();
      apply(k, tangent - k.tangent_impulse);
      k.tangent_impulse = tangent;
    }
  contact_impulses_.clear();
  if (impact) return;
  for (const ContactPoint& k : points)
    contact_impulses_.push_back({k.key, k.normal_impulse, k.tangent_impulse});
  std::sort(contact_impulses_.begin(), contact_impulses_.end(),
            [](const ContactImpulse& x, const ContactImpulse& y) { return x.key < y.key; });
}

std::vector<BodyState> Bodies::states() const {
  std::vector<BodyState> out;
  out.reserve(bodies_.size());
  for (const Body& b : bodies_) out.push_back(b.state);
  return out;
}

std::size_t Bodies::index_of(std::uint32_t id) const {
  for (std::size_t b = 0; b < bodies_.size(); ++b)
    if (bodies_[b].state.id == id) return b;
  throw std::invalid_argument("body " + std::to_string(id) + ": no body has this id");
}

namespace {

std::string body_field(std::uint32_t id) {
  return "body " + std::to_string(id);
}

}  // namespace

std::uint32_t Bodies::add(const BodyDesc& desc) {
  const std::string field = body_field(next_id_);
  if (std::string e = validate_body(desc, field, half_box_); !e.empty())
    throw std::invalid_argument(e);
  BodyState state;
  state.id = next_id_;
  state.desc = desc;
  state.position = desc.position;
  state.orientation = desc.orientation.normalized();
  if (desc.kind != BodyKind::fixed) {
    state.velocity = desc.velocity;
    state.angular_velocity = desc.angular_velocity;
  }
  BodyGeometry geometry(desc, 0.5f * cell_.minCoeff());
  Body body{state, std::move(geometry), Pose{state.orientation.toRotationMatrix(), state.position}};
  if (desc.kind == BodyKind::dynamic) {
    const MassProperties mp = mass_properties(desc);
    const double rho = *desc.density;
    body.mass = float(rho * mp.volume);
    body.centre = mp.centre.cast<float>();
    body.inertia = (rho * mp.inertia).cast<float>();
    body.inverse_inertia = (rho * mp.inertia).inverse().cast<float>();
  }
  bodies_.push_back(std::move(body));
  sample(bodies_.size() - 1);
  // The contact points: the points of a lattice of spacing a half of the fluid's (or finer, at
  // least 1/24 of the shape's largest extent) within half a spacing of the surface, projected
  // onto it, and the shape's extreme points. Each face is covered up to its edges: the boundary
  // particles' outer layer alone (at the fluid's spacing, projected) left the band along a box's
  // edges to its corners, and another body sank into it unseen
  // (BodyContactInWater.HeavyBoxSinksOntoADynamicBoxOnTheFloor).
  Body& added = bodies_.back();
  const Eigen::Vector3f reach = added.geometry.bound();
  const float step = std::max(0.5f * cell_.minCoeff(), 2 * reach.maxCoeff() / 24);
  Eigen::Vector3i count;
  for (int a = 0; a < 3; ++a) count[a] = int(std::ceil(2 * reach[a] / step)) + 1;
  for (int k = 0; k < count.z(); ++k)
    for (int j = 0; j < count.y(); ++j)
      for (int i = 0; i < count.x(); ++i) {
        const Eigen::Vector3f p = -reach + step * Eigen::Vector3f(float(i), float(j), float(k));
        const float sd = added.geometry.distance(p);
        if (std::abs(sd) < 0.5f * step) added.surface.push_back(p - sd * added.geometry.normal(p));
      }
  BodyDesc origin = desc;
  origin.position.setZero();
  origin.orientation.setIdentity();
  for (const Eigen::Vector3f& p : body_extreme_points(origin)) added.surface.push_back(p);
  forces_.push_back(BodyForce{});
  ++next_id_;
  return state.id;
}

void Bodies::remove(std::uint32_t id) {
  const std::size_t b = index_of(id);
  std::size_t kept = 0;
  for (std::size_t k = 0; k < local_.size(); ++k) {
    if (body_of_[k] == b) continue;
    local_[kept] = local_[k];
    body_of_[kept] = body_of_[k] > b ? body_of_[k] - 1 : body_of_[k];
    compression_[kept] = compression_[k];
    mass_ratio_[kept] = mass_ratio_[k];
    ++kept;
  }
  local_.resize(kept);
  body_of_.resize(kept);
  compression_.resize(kept);
  mass_ratio_.resize(kept);
  bodies_.erase(bodies_.begin() + std::ptrdiff_t(b));
  forces_.erase(forces_.begin() + std::ptrdiff_t(b));
  // The placed entries name the old boundary particles: none until the next place().
  world_.clear();
  world_velocity_.clear();
  world_mass_.clear();
  placed_.clear();
  entry_force_.clear();
}

void Bodies::discard_last() {
  remove(bodies_.back().state.id);
  --next_id_;
}

void Bodies::set_pose(std::uint32_t id, const Eigen::Vector3f& position,
                      const Eigen::Quaternionf& orientation) {
  const std::size_t b = index_of(id);
  const std::string field = body_field(id);
  if (!position.allFinite())
    throw std::invalid_argument(field + ": the position must be finite numbers (m)");
  if (!orientation.coeffs().allFinite() || orientation.norm() < 1e-6f)
    throw std::invalid_argument(field + ": the orientation must be a finite rotation");
  BodyDesc moved = bodies_[b].state.desc;
  moved.position = position;
  moved.orientation = orientation.normalized();
  for (const Eigen::Vector3f& p : body_extreme_points(moved))
    if (((p.array().abs() > half_box_.array() + 1e-6f * half_box_.maxCoeff())).any())
      throw std::invalid_argument(field + ": the " + std::string(to_string(moved.shape)) +
                                  " would reach outside the box there");
  Body& body = bodies_[b];
  body.state.position = position;
  body.state.orientation = moved.orientation;
  body.pose = {body.state.orientation.toRotationMatrix(), position};
}

void Bodies::set_velocity(std::uint32_t id, const Eigen::Vector3f& velocity,
                          const Eigen::Vector3f& angular_velocity) {
  const std::size_t b = index_of(id);
  const std::string field = body_field(id);
  if (bodies_[b].state.desc.kind == BodyKind::fixed)
    throw std::invalid_argument(field + " is static: it takes no velocity (a kinematic body does)");
  if (!velocity.allFinite() || !angular_velocity.allFinite())
    throw std::invalid_argument(field + ": velocity and angular velocity must be finite numbers");
  bodies_[b].state.velocity = velocity;
  bodies_[b].state.angular_velocity = angular_velocity;
}

bool Bodies::contains(std::size_t b, const Eigen::Vector3f& x_box, float clearance) const {
  const Body& body = bodies_[b];
  const Eigen::Vector3f local = body.pose.rotation.transpose() * (x_box - body.pose.position);
  if ((local.cwiseAbs().array() > body.geometry.bound().array() + clearance).any()) return false;
  return body.geometry.distance(local) < clearance;
}

Eigen::Vector3f Bodies::point_velocity(std::size_t b, const Eigen::Vector3f& x_box) const {
  const BodyState& s = bodies_[b].state;
  return s.velocity + s.angular_velocity.cross(x_box - s.position);
}

float Bodies::max_speed() const {
  float out = 0;
  for (const Body& b : bodies_)
    out = std::max(
        out, b.state.velocity.norm() + b.state.angular_velocity.norm() * b.geometry.bound().norm());
  return out;
}

std::vector<Eigen::Vector3f> Bodies::boundary_particles(std::size_t b) const {
  std::vector<Eigen::Vector3f> out;
  const Pose& pose = bodies_[b].pose;
  for (std::size_t k = 0; k < local_.size(); ++k)
    if (body_of_[k] == b) out.push_back(pose.position + pose.rotation * local_[k]);
  return out;
}

std::vector<SurfaceLoad> Bodies::surface_loads(std::size_t b) const {
  std::vector<SurfaceLoad> out;
  const Eigen::Matrix3f body_from_world = (world_from_box_ * bodies_[b].pose.rotation).transpose();
  // entry_force_ follows the entries placed for the last sub-step (empty after a removal).
  for (std::size_t e = 0; e < std::min(entry_force_.size(), placed_.size()); ++e) {
    const std::uint32_t k = placed_[e];
    if (body_of_[k] == b) out.push_back({local_[k], body_from_world * entry_force_[e]});
  }
  return out;
}

std::vector<float> Bodies::boundary_volumes(std::size_t b) const {
  std::vector<float> out;
  for (std::size_t k = 0; k < local_.size(); ++k)
    if (body_of_[k] == b) out.push_back(mass_ratio_[k] * cell_.prod());
  return out;
}

void Bodies::remove_fluid_inside(std::vector<Eigen::Vector3f>& position,
                                 std::vector<Eigen::Vector3f>& velocity) const {
  // A box stands on a lattice of its own (its faces are its cells' faces), while the fluid's
  // lattice falls where the fill puts it: a fluid point nearer a face than 0.35 of a spacing is
  // taken out. Nearer, it starts compressed against the box's outer layer (a/2 inside the face),
  // and the first density solve throws the water and a heavy box in it up: a cube of 2500
  // kg/m^3 rose 1.07 d at 0.15 and 1.5 d at 0.01 (Floating.HeavyBoxReleasedAtRestNeverRises, 0.009
  // d from 0.25 on). Farther out, the gap left is up to 1.35 d, which gravity closes under a
  // face and DFSPH beside one, but Müller's solver does not beside a face near the surface
  // (EffectiveFace.StillWaterRestsHalfASpacingFromEveryFaceOfAnOffLatticeBox). A sphere's or
  // capsule's layers follow its surface, the outer one about a/2 inside it as a box's, and a
  // mesh's cut cells end its mass at its surface: the same 0.35 of a spacing for every shape.
  const float clearance = 0.35f * cell_.minCoeff();
  std::size_t kept = 0;
  for (std::size_t i = 0; i < position.size(); ++i) {
    bool inside = false;
    for (std::size_t b = 0; b < bodies_.size() && !inside; ++b)
      inside = contains(b, position[i], clearance);
    if (inside) continue;
    position[kept] = position[i];
    velocity[kept] = velocity[i];
    ++kept;
  }
  position.resize(kept);
  velocity.resize(kept);
}

void Bodies::place(const Container& box, const Particles& fluid, float h) {
  world_from_box_ = box.orientation.toRotationMatrix();
  omega_ = box.angular_velocity;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
  for (const auto& x : fluid.position) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  lo -= Eigen::Vector3f::Constant(h);
  hi += Eigen::Vector3f::Constant(h);
  world_.clear();
  world_velocity_.clear();
  world_accel_.clear();
  world_mass_.clear();
  placed_.clear();
  for (std::size_t k = 0; k < local_.size(); ++k) {
    const std::uint32_t b = body_of_[k];
    const Pose& pose = bodies_[b].pose;
    const Eigen::Vector3f xbox = pose.position + pose.rotation * local_[k];
    const Eigen::Vector3f x = world_from_box_ * xbox;
    if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any()) continue;
    // The body point's velocity relative to the box, carried by the box's rotation, and its
    // acceleration: the rotations' centripetal parts and the Coriolis term of the box's turn.
    // accel is the centre of mass's (advance): the body's own turn is about that centre.
    const BodyState& s = bodies_[b].state;
    const Eigen::Vector3f r = xbox - (pose.position + pose.rotation * bodies_[b].centre);
    const Eigen::Vector3f u = world_from_box_ * point_velocity(b, xbox);
    world_.push_back(x);
    world_velocity_.push_back(u + omega_.cross(x));
    world_accel_.push_back(omega_.cross(omega_.cross(x)) + 2 * omega_.cross(u) +
                           world_from_box_ * (bodies_[b].accel + s.angular_velocity.cross(
                                                                     s.angular_velocity.cross(r))));
    world_mass_.push_back(mass_ratio_[k]);
    placed_.push_back(std::uint32_t(k));
  }
}

void Bodies::add_force(std::uint32_t entry, const Eigen::Vector3f& f) {
  const std::uint32_t b = body_of_[placed_[entry]];
  const Eigen::Vector3f centre = world_from_box_ * bodies_[b].pose.position;
  forces_[b].force += f;
  entry_force_[entry] += f;
  forces_[b].torque += (world_[entry] - centre).cross(f);
}

void Bodies::mueller_boundary(StageContext& ctx) {
  WallGhosts& gh = ctx.ghosts;
  FluidFields& g = gh.fields;
  FluidFields& f = ctx.fields;
  Particles& ps = ctx.particles;
  const DensityKernel w = ctx.kernels.density;
  const float m = ctx.mass;
  const float k = float(ctx.params.stiffness);
  const float rho0 = float(ctx.params.rest_density);
  const bool clamp = ctx.params.clamp_negative_pressure != 0;
  const Eigen::Vector3f gravity(0, -float(ctx.params.gravity), 0);
  const std::vector<std::uint32_t> slots = body_slots(gh);
  const std::ptrdiff_t count = std::ptrdiff_t(slots.size());
  std::vector<float> pb(slots.size()), rhob(slots.size());
  // Adami et al. 2012, eq. 27, with the density kernel's weights; rho_b from the equation of
  // state, kept above rho0 / 2 under a strong suction.
  const auto extrapolate = [&] {
#pragma omp parallel for schedule(dynamic, 64)
    for (std::ptrdiff_t q = 0; q < count; ++q) {
      const std::uint32_t s = slots[std::size_t(q)];
      const Eigen::Vector3f xb(g.x[s], g.y[s], g.z[s]);
      float sum_w = 0, sum_pw = 0;
      Eigen::Vector3f sum_rw = Eigen::Vector3f::Zero();
      fluid_near(ctx, xb, w.h2, [&](std::uint32_t j, const Eigen::Vector3f& d, float r2) {
        const float wj = w.value(r2);
        sum_w += wj;
        sum_pw += ps.pressure[j] * wj;
        sum_rw += (wj * ps.density[j]) * d;
      });
      const Eigen::Vector3f accel = world_accel_[gh.source[s] & ~WallGhosts::kBodyEntry];
      float p = sum_w > 0 ? (sum_pw + (gravity - accel).dot(sum_rw)) / sum_w : 0.0f;
      if (clamp && p < 0) p = 0;
      pb[std::size_t(q)] = p;
      rhob[std::size_t(q)] = std::max(rho0 + p / k, 0.5f * rho0);
    }
  };
  // The density stage summed every boundary particle with the fluid's mass m; its own is
  // m_b = r_b m (r_b = mass_ratio_: its cell's volume over the fluid's). And the boundary
  // particles are on the uncompressed lattice, the fluid beside them is compressed by p / k: each
  // boundary particle's share of the density sum is taken at its own density, m_b rho_b / rho0
  // (a fixed volume m_b / rho0), else the fluid beside a body sums too little and
  // its pressure falls short of the hydrostatic one (0.77 of it under the submerged box of
  // tests/sim/bodies_flow_test.cpp). rho_b depends on the fluid's pressure and that on rho_b:
  // the last sub-step's rho_b starts each sub-step (a fixed-point iteration carried along the
  // steps; four passes within one sub-step instead gave 0.94 of the hydrostatic pressure there).
  std::vector<std::uint32_t> touched;
  const std::vector<float> uncorrected(ps.density);  // the fluid-only sums
  for (int pass = 0; pass < kPasses; ++pass) {
    for (const std::uint32_t j : touched) ps.density[j] = uncorrected[j];
    touched.clear();
    for (std::ptrdiff_t q = 0; q < count; ++q) {
      const std::uint32_t s = slots[std::size_t(q)];
      const std::uint32_t particle = placed_[gh.source[s] & ~WallGhosts::kBodyEntry];
      const float extra =
          m * w.value_coef * (mass_ratio_[particle] * (1 + compression_[particle]) - 1);
      if (extra == 0) continue;
      fluid_near(ctx, Eigen::Vector3f(g.x[s], g.y[s], g.z[s]), w.h2,
                 [&](std::uint32_t j, const Eigen::Vector3f&, float r2) {
                   ps.density[j] += extra * w.shape(r2);
                   touched.push_back(j);
                 });
    }
    for (const std::uint32_t j : touched) {
      float p = k * (ps.density[j] - rho0);
      if (clamp && p < 0) p = 0;
      ps.pressure[j] = p;
      f.inv_density[j] = 1 / ps.density[j];
      f.pressure_density[j] = p / ps.density[j];
    }
    if (!touched.empty()) gh.copy_from_sources(f);  // the walls' images of the corrected fluid
    extrapolate();
    for (std::ptrdiff_t q = 0; q < count; ++q) {
      const std::uint32_t s = slots[std::size_t(q)];
      compression_[placed_[gh.source[s] & ~WallGhosts::kBodyEntry]] =
          rhob[std::size_t(q)] / rho0 - 1;
    }
  }
  std::vector<Eigen::Vector3f> slot_force(world_.size(), Eigen::Vector3f::Zero());
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t q = 0; q < count; ++q) {
    const std::uint32_t s = slots[std::size_t(q)];
    const float p = pb[std::size_t(q)], rho = rhob[std::size_t(q)];
    // The pair terms of force_stage.cpp are linear in the neighbour's 1/rho_j and p_j/rho_j and
    // take the fluid's mass m for it: a boundary entry's carry its mass ratio, r_b / rho_b and
    // r_b p_b / rho_b, so that its pressure and viscosity terms are m_b's.
    const float ratio = world_mass_[gh.source[s] & ~WallGhosts::kBodyEntry];
    g.inv_density[s] = ratio / rho;
    g.pressure_density[s] = ratio * p / rho;
    // The reaction of the pressure pair term on the fluid (force_stage.cpp),
    // m m_b (p_j + p_b) / (rho_j rho_b) grad W_jb.
    Eigen::Vector3f force = Eigen::Vector3f::Zero();
    const float mm = m * m * ratio;
    fluid_near(ctx, Eigen::Vector3f(g.x[s], g.y[s], g.z[s]), w.h2,
               [&](std::uint32_t j, const Eigen::Vector3f& d, float) {
                 force -= (mm * (ps.pressure[j] + p) * f.inv_density[j] / rho) * w.gradient(d);
               });
    slot_force[gh.source[s] & ~WallGhosts::kBodyEntry] = force;
  }
  std::fill(forces_.begin(), forces_.end(), BodyForce{});
  entry_force_.assign(world_.size(), Eigen::Vector3f::Zero());
  for (std::size_t e = 0; e < world_.size(); ++e) add_force(std::uint32_t(e), slot_force[e]);
  fluid_mass_ = m;
}

void Bodies::dfsph_boundary(StageContext& ctx) {
  // Summed by the solves and viscosity.
  std::fill(forces_.begin(), forces_.end(), BodyForce{});
  entry_force_.assign(world_.size(), Eigen::Vector3f::Zero());
  fluid_mass_ = ctx.mass;
  WallGhosts& gh = ctx.ghosts;
  const Particles& ps = ctx.particles;
  const CubicSplineKernel& w = ctx.kernels.cubic;
  const float inv_rho0 = 1.0f / float(ctx.params.rest_density);
  const Eigen::Vector3f gravity(0, -float(ctx.params.gravity), 0);
  gh.body_start.assign(gh.size() + 1, 0);
  gh.body_fluid.clear();
  gh.body_weight.clear();
  gh.body_hydrostatic.assign(gh.size(), 0.0f);
  for (std::size_t s = 0; s < gh.size(); ++s) {
    gh.body_start[s] = std::uint32_t(gh.body_fluid.size());
    if (!(gh.source[s] & WallGhosts::kBodyEntry)) continue;
    const std::uint32_t entry = gh.source[s] & ~WallGhosts::kBodyEntry;
    // 1/rho0 times the mass ratio (the viscosity's pair term: see mueller_boundary).
    gh.fields.inv_density[s] = world_mass_[entry] * inv_rho0;
    gh.fields.pressure_density[s] = 0;
    // The Shepard weights W_bj / sum_j W_bj of the fluid around it: its stiffness in the solves
    // is theirs, as Adami et al. 2012 extrapolate the pressure, and the hydrostatic difference
    // between it and them, (g - a_b) . sum_j W_bj (x_b - x_j) / (rho0 sum_j W_bj), is added once
    // a sub-step by the density solve; not below the stiffness they had, so that the boundary
    // never pulls (a liquid's pressure pushes).
    const std::size_t first = gh.body_fluid.size();
    float sum = 0, base = 0;
    Eigen::Vector3f sum_d = Eigen::Vector3f::Zero();
    fluid_near(ctx, Eigen::Vector3f(gh.fields.x[s], gh.fields.y[s], gh.fields.z[s]), w.h2,
               [&](std::uint32_t j, const Eigen::Vector3f& d, float r2) {
                 const float wj = w.shape(r2);
                 if (!(wj > 0)) return;
                 gh.body_fluid.push_back(j);
                 gh.body_weight.push_back(wj);
                 sum += wj;
                 sum_d += wj * d;
                 base += wj * (ps.dfsph_density_kappa[j] + ps.dfsph_divergence_kappa[j]);
               });
    if (!(sum > 0)) continue;
    for (std::size_t u = first; u < gh.body_weight.size(); ++u) gh.body_weight[u] /= sum;
    const float hydrostatic = (gravity - world_accel_[entry]).dot(sum_d) / sum * inv_rho0;
    gh.body_hydrostatic[s] = std::max(hydrostatic, -base / sum);
  }
  gh.body_start[gh.size()] = std::uint32_t(gh.body_fluid.size());
}

void Bodies::dfsph_forces(StageContext& ctx, const DfsphFields& df) {
  const WallGhosts& gh = ctx.ghosts;
  const Particles& ps = ctx.particles;
  const PairList& pl = df.pairs;
  const float m = ctx.mass;
  // Both solves' stiffness summed over the sub-step, kappa + kappa^v, per fluid particle and,
  // averaged as in the solves, per body entry: the velocity corrections were
  // -dt (kappa_i + kappa_b) m grad W_ib.
  const auto kappa = [&](std::uint32_t i) {
    return ps.dfsph_density_kappa[i] + ps.dfsph_divergence_kappa[i];
  };
  const FluidFields& f = ctx.fields;
  const FluidFields& g = gh.fields;
  const std::size_t n = ps.size(), ghosts = gh.size();
  for (std::size_t i = 0; i < n; ++i) {
    const float ki = kappa(std::uint32_t(i));
    const Eigen::Vector3f xi(f.x[i], f.y[i], f.z[i]);
    // The pairs' index space: fluid j < n, ghost k as n + k, then the padding's dummy
    // (dfsph_solver.h: PairList); m grad W_ib = w_ib (x_i - x_b).
    for (std::uint32_t q = pl.start[i]; q < pl.start[i + 1]; ++q) {
      const std::uint32_t j = pl.j[q];
      if (j < n || j >= n + ghosts || pl.w[q] == 0) continue;
      const std::uint32_t slot = j - std::uint32_t(n);
      const std::uint32_t source = gh.source[slot];
      if (!(source & WallGhosts::kBodyEntry)) continue;
      float kb = gh.body_hydrostatic[slot];
      for (std::uint32_t u = gh.body_start[slot]; u < gh.body_start[slot + 1]; ++u)
        kb += gh.body_weight[u] * kappa(gh.body_fluid[u]);
      if (ki + kb == 0) continue;
      const Eigen::Vector3f xb(g.x[slot], g.y[slot], g.z[slot]);
      add_force(source & ~WallGhosts::kBodyEntry, m * (ki + kb) * pl.w[q] * (xi - xb));
    }
  }
}

namespace {

// Rounds of the projection per particle (Bodies::enforce): a particle put out of one body may be
// put into another touching it, and is put out of that one in the next round.
constexpr int kProjectionRounds = 3;

}  // namespace

Bodies::Contact Bodies::enforce(const Container& box, Particles& ps, std::ptrdiff_t only) {
  const Eigen::Matrix3f world_from_box = box.orientation.toRotationMatrix();
  const Eigen::Matrix3f box_from_world = world_from_box.transpose();
  const Eigen::Vector3f omega = box.angular_velocity;
  // A particle is put this far outside a body: the walls' least margin (container.h), 1e-4 h,
  // under both solvers. DFSPH's walls keep d/4 for their mirror images (Simulation::container);
  // a body's boundary particles are no images, and the fluid lattice puts its first layer
  // anywhere from 0.01 d (Bodies::face_tolerance) to d off a face: a margin of d/4 would move the
  // particles nearer than that at the first sub-step, a density error of 8% beside the face that
  // the density solve answers by throwing the water, and a body in it, upwards
  // (Floating.HeavyBoxReleasedAtRestNeverRises).
  const float margin = std::min(box.margin, std::max(1e-4f * depth_, 1e-6f * half_box_.maxCoeff()));
  const float e = box.restitution;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
  const std::size_t count = bodies_.size();
  const auto local_of = [&](std::size_t b, const Eigen::Vector3f& xbox) {
    const Pose& pose = bodies_[b].pose;
    return Eigen::Vector3f(pose.rotation.transpose() * (xbox - pose.position));
  };
  const auto box_of = [&](std::size_t b, const Eigen::Vector3f& local) {
    const Pose& pose = bodies_[b].pose;
    return Eigen::Vector3f(pose.position + pose.rotation * local);
  };
  // Where the walls' collision leaves a particle (enforce_container): within the walls' margin.
  const auto in_container = [&](const Eigen::Vector3f& xbox) {
    return (xbox.cwiseAbs().array() <= (box.half_size.array() - box.margin)).all();
  };
  // The signed distance to body b, or +infinity beyond its bounding box (and the margin).
  const auto distance_to = [&](std::size_t b, const Eigen::Vector3f& xbox) {
    const Eigen::Vector3f local = local_of(b, xbox);
    const BodyGeometry& g = bodies_[b].geometry;
    if ((local.cwiseAbs().array() > g.bound().array() + margin).any())
      return std::numeric_limits<float>::infinity();
    return g.distance(local);
  };
  // The signed distance to the union of the bodies: outside all of them when >= 0.
  const auto union_distance = [&](const Eigen::Vector3f& xbox) {
    float out = std::numeric_limits<float>::infinity();
    for (std::size_t b = 0; b < count; ++b) out = std::min(out, distance_to(b, xbox));
    return out;
  };
  // Out of body b alone, from `local` (its frame) at distance s < margin: onto the surface plus
  // the margin along the normal, by secant steps on the distance (a mesh's interpolated distance
  // grows more slowly than 1 across a face near its edges and corners: one step along the normal
  // fell short there). Returns the new point (body frame) and the normal there; false when that
  // does not lead out of the body into the container (then escape() below).
  const auto out_of = [&](std::size_t b, const Eigen::Vector3f& local, float s,
                          Eigen::Vector3f& moved, Eigen::Vector3f& normal_local) {
    const BodyGeometry& g = bodies_[b].geometry;
    normal_local = g.normal(local);
    moved = local;
    float sd = s, slope = 1;
    for (int it = 0; it < 16 && sd < margin; ++it) {
      const Eigen::Vector3f dir = it == 0 ? normal_local : g.normal(moved);
      const float step = (margin - sd) / slope;
      moved += step * dir;
      const float next = g.distance(moved);
      slope = std::clamp((next - sd) / step, 0.1f, 1.0f);
      sd = next;
      if (sd >= 0 && it > 0) break;
    }
    return sd >= 0 && in_container(box_of(b, moved));
  };
  // Out of every body at once, from xbox (box frame) inside at least one: a particle caught
  // between two touching bodies, which each put it into the other, or between a body and a wall
  // (in the corner under a box on the floor the nearest way out leads through the floor). Along
  // the box's axes, the axes of the bodies it is in and their normals there, to the nearest
  // point outside all the bodies and inside the container. Marched by the union's distance (at
  // least a twentieth of a spacing, so a thin layer of contact is crossed in a few steps), then
  // bisected back to the first point outside.
  const auto escape = [&](const Eigen::Vector3f& xbox, Eigen::Vector3f& out, Eigen::Vector3f& way) {
    std::vector<Eigen::Vector3f> dirs;
    float reach = depth_;
    for (int a = 0; a < 6; ++a) {
      Eigen::Vector3f dir = Eigen::Vector3f::Zero();
      dir[a / 2] = a % 2 ? 1.0f : -1.0f;
      dirs.push_back(dir);
    }
    for (std::size_t b = 0; b < count; ++b) {
      if (!(distance_to(b, xbox) < margin)) continue;
      const Pose& pose = bodies_[b].pose;
      for (int a = 0; a < 3; ++a) {
        dirs.push_back(pose.rotation.col(a));
        dirs.push_back(-pose.rotation.col(a));
      }
      const Eigen::Vector3f normal = pose.rotation * bodies_[b].geometry.normal(local_of(b, xbox));
      dirs.push_back(normal);
      dirs.push_back(-normal);
      reach += 2 * bodies_[b].geometry.bound().norm();
    }
    const float least = 0.05f * cell_.minCoeff();
    float best = std::numeric_limits<float>::infinity();
    for (const Eigen::Vector3f& dir : dirs) {
      float before = 0, t = 0;
      bool found = false;
      for (int it = 0; it < 256 && t < std::min(best, reach); ++it) {
        const Eigen::Vector3f p = xbox + t * dir;
        const float d = union_distance(p);
        if (d >= margin && in_container(p)) {
          found = true;
          break;
        }
        before = t;
        t += std::max(std::abs(d), least);
      }
      if (!found || t >= best) continue;
      for (int it = 0; it < 12; ++it) {
        const float mid = 0.5f * (before + t);
        const Eigen::Vector3f p = xbox + mid * dir;
        if (union_distance(p) >= margin && in_container(p))
          t = mid;
        else
          before = mid;
      }
      best = t;
      out = xbox + t * dir;
      way = dir;
    }
    return best < std::numeric_limits<float>::infinity();
  };
  int corrected = 0;
  float deepest = 0;
#pragma omp parallel for schedule(static) reduction(+ : corrected) reduction(max : deepest) \
    if (n > 20000)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    // The velocity relative to body b at the particle (its own motion, turned with the box:
    // omega x r) loses its inward normal part (normal_box, box frame), scaled by the restitution;
    // the fluid's change of momentum, m (v' - v) per unit particle mass, is taken from a dynamic
    // body (apply_impulses scales by the particle mass).
    const auto reflect = [&](std::size_t b, const Eigen::Vector3f& xbox,
                             const Eigen::Vector3f& normal_box) {
      const Eigen::Vector3f x = world_from_box * xbox;
      const Eigen::Vector3f normal = world_from_box * normal_box;
      const Eigen::Vector3f wall = omega.cross(x) + world_from_box * point_velocity(b, xbox);
      Eigen::Vector3f u = ps.velocity[i] - wall;
      const float un = u.dot(normal);
      if (un < 0) u -= (1 + e) * un * normal;
      ps.position[i] = x;
      const Eigen::Vector3f before = ps.velocity[i];
      ps.velocity[i] = u + wall;
      if (bodies_[b].state.desc.kind == BodyKind::dynamic) {
        const Eigen::Vector3f dp = ps.velocity[i] - before;
        const Eigen::Vector3f arm = x - world_from_box * bodies_[b].pose.position;
#pragma omp critical(sph_body_impulse)
        {
          bodies_[b].impulse -= dp;
          bodies_[b].angular_impulse -= arm.cross(dp);
        }
      }
    };
    Eigen::Vector3f xbox = box_from_world * ps.position[i];
    bool touched = false, was_inside = false;
    for (int round = 0; round < kProjectionRounds; ++round) {
      bool moved_any = false;
      for (std::size_t b = 0; b < count; ++b) {
        // set_body_pose's projection starts from the body moved, then takes in every body.
        if (only >= 0 && !touched && std::ptrdiff_t(b) != only) continue;
        const float s = distance_to(b, xbox);
        if (!(s < margin)) continue;
        if (s < 0) {
          was_inside = true;
          deepest = std::max(deepest, -s);
        }
        Eigen::Vector3f moved, normal_local;
        touched = true;
        if (!out_of(b, local_of(b, xbox), s, moved, normal_local)) continue;
        xbox = box_of(b, moved);
        reflect(b, xbox, bodies_[b].pose.rotation * normal_local);
        moved_any = true;
      }
      if (!moved_any) break;
    }
    if (touched && union_distance(xbox) < 0) {
      Eigen::Vector3f out, way;
      if (escape(xbox, out, way)) {
        const Eigen::Vector3f from = xbox;
        xbox = out;
        ps.position[i] = world_from_box * xbox;
        // Against every body it now touches: along the way out for those it came out of (on an
        // edge, as where a box stands on the floor, the distance's gradient there is the edge's
        // diagonal, and reflecting along it left the particle heading back in), else along the
        // body's normal.
        for (std::size_t b = 0; b < count; ++b)
          if (distance_to(b, xbox) < 2 * margin + 1e-6f * half_box_.maxCoeff())
            reflect(b, xbox,
                    distance_to(b, from) < 0
                        ? way
                        : Eigen::Vector3f(bodies_[b].pose.rotation *
                                          bodies_[b].geometry.normal(local_of(b, xbox))));
      }
    }
    corrected += int(was_inside);
  }
  return {corrected, deepest};
}

int Bodies::count_inside(const Container& box, const Particles& ps) const {
  const Eigen::Matrix3f box_from_world = box.orientation.toRotationMatrix().transpose();
  int inside = 0;
  const std::ptrdiff_t n = std::ptrdiff_t(ps.size());
#pragma omp parallel for schedule(static) reduction(+ : inside) if (n > 20000)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const Eigen::Vector3f xbox = box_from_world * ps.position[i];
    for (std::size_t b = 0; b < bodies_.size(); ++b)
      if (contains(b, xbox, 0)) {
        ++inside;
        break;
      }
  }
  return inside;
}

}  // namespace sph
