#include "measures.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace sph::report {

HydrostaticProfile::HydrostaticProfile(const HydrostaticSetup& setup)
    : setup_(setup), sum_p_(setup.bins, 0.0), sum_rho_(setup.bins, 0.0), count_(setup.bins, 0) {
  if (setup.bins < 3 || !(setup.height > 0))
    throw std::invalid_argument("hydrostatic profile: need at least 3 bins and a positive height");
}

void HydrostaticProfile::add(std::span<const Eigen::Vector3f> position,
                             std::span<const float> pressure, std::span<const float> density) {
  const double width = setup_.height / setup_.bins;
  for (std::size_t i = 0; i < position.size(); ++i) {
    const double above = position[i].y() - setup_.floor_y;
    if (above < 0 || above >= setup_.height) continue;  // the fuzzy surface layer is left out
    const int bin = std::min(setup_.bins - 1, static_cast<int>(above / width));
    sum_p_[bin] += pressure[i];
    sum_rho_[bin] += density[i];
    ++count_[bin];
  }
}

HydrostaticProfile::Result HydrostaticProfile::result() const {
  const auto& s = setup_;
  const double width = s.height / s.bins;
  const double p_scale = s.rest_density * s.gravity * s.height;  // rho0 g H, Pa
  Result r;
  double sq = 0, sq_interior = 0;
  int n_interior = 0;
  // Straight-line fit rho(y)/rho0 - 1 = a + b y over the interior bins (least squares).
  double sy = 0, se = 0, syy = 0, sye = 0;
  double pe = 0, ee = 0;  // for the pressure scale: sum p * expected, sum expected^2
  for (int b = 0; b < s.bins; ++b) {
    if (count_[b] == 0) {
      ++r.empty_bins;
      continue;
    }
    const double y = (b + 0.5) * width;
    const double p = sum_p_[b] / count_[b];
    const double rho = sum_rho_[b] / count_[b];
    const double expected = s.rest_density * s.gravity * (s.height - y);  // p = rho0 g (H - y)
    r.bin_centre.push_back(y);
    r.bin_pressure.push_back(p);
    r.bin_expected.push_back(expected);
    r.bin_density.push_back(rho);
    const double e = (p - expected) / p_scale;
    sq += e * e;
    pe += p * expected;
    ee += expected * expected;
    if (y >= s.support && s.height - y >= s.support) {
      sq_interior += e * e;
      ++n_interior;
      const double compression = rho / s.rest_density - 1.0;
      sy += y;
      se += compression;
      syy += y * y;
      sye += y * compression;
    }
  }
  const int filled = s.bins - r.empty_bins;
  if (filled < 3)
    throw std::runtime_error("hydrostatic profile: only " + std::to_string(filled) + " of " +
                             std::to_string(s.bins) +
                             " depth bins hold particles (the column is not where it should be)");
  if (n_interior < 2)
    throw std::runtime_error(
        "hydrostatic profile: fewer than 2 depth bins lie h away from the "
        "floor and the surface; make the column taller or h smaller");
  r.pressure_rms = std::sqrt(sq / filled);
  r.pressure_scale = ee > 0 ? pe / ee : 0;
  double shape = 0;
  for (std::size_t b = 0; b < r.bin_centre.size(); ++b) {
    const double d = (r.bin_pressure[b] - r.pressure_scale * r.bin_expected[b]) / p_scale;
    shape += d * d;
  }
  r.pressure_shape_rms = std::sqrt(shape / filled);
  r.pressure_rms_interior = std::sqrt(sq_interior / n_interior);
  const double n = n_interior;
  const double slope = (n * sye - sy * se) / (n * syy - sy * sy);
  r.bottom_compression = (se - slope * sy) / n;  // the fit's value at y = 0 (the floor)
  r.bottom_compression_expected = s.gravity * s.height / s.stiffness;  // delta rho/rho0 = g H / k
  return r;
}

namespace {

// Shared by front_position and height_at_wall: the largest coordinate among `values` that has
// `support_count` other values within `gap` below it.
double supported_maximum(std::vector<double>& values, double gap, int support_count) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end(), std::greater<>());
  const std::size_t k = static_cast<std::size_t>(std::max(support_count, 0));
  for (std::size_t i = 0; i + k < values.size(); ++i)
    if (values[i] - values[i + k] <= gap) return values[i];
  return values.front();  // too few particles to tell spray from bulk
}

}  // namespace

double front_position(std::span<const Eigen::Vector3f> position, double back_x, double floor_y,
                      double band, double gap, int support_count) {
  std::vector<double> x;
  for (const auto& p : position)
    if (p.y() >= floor_y && p.y() < floor_y + band) x.push_back(p.x() - back_x);
  return supported_maximum(x, gap, support_count);
}

double height_at_wall(std::span<const Eigen::Vector3f> position, double back_x, double floor_y,
                      double band, double gap, int support_count) {
  std::vector<double> y;
  for (const auto& p : position)
    if (p.x() >= back_x && p.x() < back_x + band) y.push_back(p.y() - floor_y);
  return supported_maximum(y, gap, support_count);
}

double interpolate(std::span<const double> t, std::span<const double> y, double t_query) {
  if (t.empty() || t.size() != y.size())
    throw std::invalid_argument("interpolate: empty series or mismatched lengths");
  if (t_query <= t.front()) return y.front();
  if (t_query >= t.back()) return y.back();
  const auto it = std::upper_bound(t.begin(), t.end(), t_query);
  const std::size_t j = static_cast<std::size_t>(it - t.begin());
  const double w = (t_query - t[j - 1]) / (t[j] - t[j - 1]);
  return y[j - 1] + w * (y[j] - y[j - 1]);
}

double rms_against_reference(std::span<const double> run_t, std::span<const double> run_z,
                             std::span<const double> ref_t, std::span<const double> ref_z) {
  if (ref_t.empty() || ref_t.size() != ref_z.size())
    throw std::invalid_argument("reference series empty or mismatched");
  if (run_t.empty() || run_t.front() > ref_t.front() || run_t.back() < ref_t.back()) {
    std::ostringstream msg;
    msg << "the run covers T in [" << (run_t.empty() ? 0 : run_t.front()) << ", "
        << (run_t.empty() ? 0 : run_t.back()) << "] but the reference needs [" << ref_t.front()
        << ", " << ref_t.back() << "]";
    throw std::runtime_error(msg.str());
  }
  double sq = 0;
  for (std::size_t i = 0; i < ref_t.size(); ++i) {
    const double d = interpolate(run_t, run_z, ref_t[i]) - ref_z[i];
    sq += d * d;
  }
  return std::sqrt(sq / ref_t.size());
}

namespace {

double shifted_rms(std::span<const double> run_t, std::span<const double> run_z,
                   std::span<const double> ref_t, std::span<const double> ref_z, double shift) {
  double sq = 0;
  for (std::size_t i = 0; i < ref_t.size(); ++i) {
    const double d = interpolate(run_t, run_z, ref_t[i] - shift) - ref_z[i];
    sq += d * d;
  }
  return std::sqrt(sq / ref_t.size());
}

}  // namespace

TimeShiftFit best_time_shift(std::span<const double> run_t, std::span<const double> run_z,
                             std::span<const double> ref_t, std::span<const double> ref_z,
                             double max_shift) {
  if (ref_t.empty() || ref_t.size() != ref_z.size())
    throw std::invalid_argument("reference series empty or mismatched");
  if (!(max_shift > 0)) throw std::invalid_argument("best_time_shift: max_shift must be > 0");
  if (run_t.empty() || run_t.back() < ref_t.back() + max_shift) {
    std::ostringstream msg;
    msg << "the run ends at T = " << (run_t.empty() ? 0 : run_t.back()) << " but a shift of up to "
        << max_shift << " needs it to reach " << ref_t.back() + max_shift;
    throw std::runtime_error(msg.str());
  }
  constexpr int kGrid = 1000;
  const double step = max_shift / kGrid;
  TimeShiftFit best{-max_shift, shifted_rms(run_t, run_z, ref_t, ref_z, -max_shift)};
  for (int k = -kGrid + 1; k <= kGrid; ++k) {
    const double s = k * step;
    const double r = shifted_rms(run_t, run_z, ref_t, ref_z, s);
    if (r < best.rms) best = {s, r};
  }
  // Golden section on [best - step, best + step]: the RMS is piecewise smooth in the shift.
  const double phi = 0.5 * (std::sqrt(5.0) - 1);
  double a = best.shift - step, b = best.shift + step;
  for (int it = 0; it < 40; ++it) {
    const double c = b - phi * (b - a), d = a + phi * (b - a);
    if (shifted_rms(run_t, run_z, ref_t, ref_z, c) < shifted_rms(run_t, run_z, ref_t, ref_z, d))
      b = d;
    else
      a = c;
  }
  const double s = 0.5 * (a + b);
  const double r = shifted_rms(run_t, run_z, ref_t, ref_z, s);
  if (r < best.rms) best = {s, r};
  return best;
}

double fitted_slope(std::span<const double> t, std::span<const double> y, double t_lo,
                    double t_hi) {
  if (t.size() != y.size()) throw std::invalid_argument("fitted_slope: mismatched lengths");
  double n = 0, st = 0, sy = 0;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= t_lo && t[i] <= t_hi) n += 1, st += t[i], sy += y[i];
  double stt = 0, sty = 0;
  if (n > 0)
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= t_lo && t[i] <= t_hi) {
        const double dt = t[i] - st / n;
        stt += dt * dt;
        sty += dt * (y[i] - sy / n);
      }
  if (n < 2 || !(stt > 0)) {
    std::ostringstream msg;
    msg << "fewer than two distinct samples in T = [" << t_lo << ", " << t_hi << "]";
    throw std::runtime_error(msg.str());
  }
  return sty / stt;
}

Reference read_reference_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open reference data " + path);
  Reference ref;
  std::string line;
  bool header_seen = false;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line.empty() || line[0] == '#') continue;
    if (!header_seen) {
      if (line.rfind("T,Z", 0) != 0)
        throw std::runtime_error(path + ":" + std::to_string(line_no) +
                                 ": expected the header 'T,Z', got '" + line + "'");
      header_seen = true;
      continue;
    }
    std::istringstream fields(line);
    double t = 0, z = 0;
    char comma = 0;
    if (!(fields >> t >> comma >> z) || comma != ',')
      throw std::runtime_error(path + ":" + std::to_string(line_no) +
                               ": expected 'T,Z' numbers, got '" + line + "'");
    if (!ref.t.empty() && t <= ref.t.back())
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": T must increase");
    ref.t.push_back(t);
    ref.z.push_back(z);
  }
  if (ref.t.size() < 2) throw std::runtime_error(path + ": fewer than two data points");
  return ref;
}

namespace {

struct LinearFit {
  double residual = 0;
  double amplitude = 0;
};

// Least squares of s against the columns [1, t, cos(w t), sin(w t)].
LinearFit fit_at(std::span<const double> t, std::span<const double> s, double omega) {
  Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
  Eigen::Vector4d atb = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector4d row(1.0, t[i], std::cos(omega * t[i]), std::sin(omega * t[i]));
    ata += row * row.transpose();
    atb += row * s[i];
  }
  const Eigen::Vector4d c = ata.ldlt().solve(atb);
  LinearFit fit;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double model =
        c[0] + c[1] * t[i] + c[2] * std::cos(omega * t[i]) + c[3] * std::sin(omega * t[i]);
    fit.residual += (s[i] - model) * (s[i] - model);
  }
  fit.amplitude = std::hypot(c[2], c[3]);
  return fit;
}

}  // namespace

OscillationFit fit_oscillation(std::span<const double> t, std::span<const double> s,
                               double omega_min, double omega_max) {
  if (t.size() != s.size() || t.size() < 8)
    throw std::invalid_argument("fit_oscillation: need at least 8 samples of equal-length series");
  if (!(omega_min > 0) || !(omega_max > omega_min))
    throw std::invalid_argument("fit_oscillation: need 0 < omega_min < omega_max");
  // Variance left after removing a straight line: what the oscillation has to explain.
  const double n = static_cast<double>(t.size());
  double st = 0, ss = 0, stt = 0, sts = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    st += t[i];
    ss += s[i];
    stt += t[i] * t[i];
    sts += t[i] * s[i];
  }
  const double slope = (n * sts - st * ss) / (n * stt - st * st);
  const double offset = (ss - slope * st) / n;
  double detrended = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double d = s[i] - offset - slope * t[i];
    detrended += d * d;
  }
  // A fine scan (the residual has many local minima), then golden-section refinement.
  constexpr int kScan = 1500;
  const double step = (omega_max - omega_min) / kScan;
  double best_omega = omega_min, best_residual = fit_at(t, s, omega_min).residual;
  for (int i = 1; i <= kScan; ++i) {
    const double w = omega_min + i * step;
    const double r = fit_at(t, s, w).residual;
    if (r < best_residual) best_residual = r, best_omega = w;
  }
  double lo = std::max(omega_min, best_omega - step), hi = std::min(omega_max, best_omega + step);
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int it = 0; it < 60; ++it) {
    const double a = hi - golden * (hi - lo), b = lo + golden * (hi - lo);
    if (fit_at(t, s, a).residual < fit_at(t, s, b).residual)
      hi = b;
    else
      lo = a;
  }
  OscillationFit out;
  out.omega = 0.5 * (lo + hi);
  const LinearFit fit = fit_at(t, s, out.omega);
  out.amplitude = fit.amplitude;
  out.r_squared = detrended > 0 ? 1.0 - fit.residual / detrended : 0.0;
  return out;
}

double quadrupole_deformation(std::span<const Eigen::Vector3f> position) {
  if (position.empty()) return 0;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : position) centre += p.cast<double>();
  centre /= static_cast<double>(position.size());
  double q = 0, r2 = 0;
  for (const auto& p : position) {
    const Eigen::Vector3d d = p.cast<double>() - centre;
    q += 2 * d.z() * d.z() - d.x() * d.x() - d.y() * d.y();
    r2 += d.squaredNorm();
  }
  return r2 > 0 ? q / r2 : 0.0;
}

double surface_level(std::span<const Eigen::Vector3f> position, const Eigen::Vector3f& box_size,
                     float d, float keep_out) {
  const Eigen::Vector3f half = 0.5f * box_size;
  const int nx = std::max(1, int(std::round(2 * half.x() / d)));
  const int nz = std::max(1, int(std::round(2 * half.z() / d)));
  std::vector<float> top(std::size_t(nx * nz), -std::numeric_limits<float>::infinity());
  for (const auto& x : position) {
    const int i = std::clamp(int((x.x() + half.x()) / d), 0, nx - 1);
    const int k = std::clamp(int((x.z() + half.z()) / d), 0, nz - 1);
    top[std::size_t(i + nx * k)] = std::max(top[std::size_t(i + nx * k)], x.y());
  }
  double sum = 0;
  int n = 0;
  for (int k = 0; k < nz; ++k)
    for (int i = 0; i < nx; ++i) {
      const float cx = -half.x() + (float(i) + 0.5f) * d, cz = -half.z() + (float(k) + 0.5f) * d;
      const float t = top[std::size_t(i + nx * k)];
      if (std::max(std::abs(cx), std::abs(cz)) < keep_out || !std::isfinite(t)) continue;
      sum += t;
      ++n;
    }
  return n > 0 ? sum / n + 0.5 * d : std::numeric_limits<double>::quiet_NaN();
}

HydrostaticFit wall_pressure_fit(std::span<const Eigen::Vector3f> position,
                                 std::span<const float> pressure, const Eigen::Vector3f& box_size,
                                 float d, float keep_out, double top) {
  const Eigen::Vector3f half = 0.5f * box_size;
  const int nx = std::max(1, int(std::round(2 * half.x() / d)));
  const int nz = std::max(1, int(std::round(2 * half.z() / d)));
  const double bottom = -half.y() + 2.0 * d;
  double sy = 0, sp = 0, syy = 0, syp = 0;
  HydrostaticFit fit;
  for (std::size_t n = 0; n < position.size(); ++n) {
    const Eigen::Vector3f& x = position[n];
    const int i = std::clamp(int((x.x() + half.x()) / d), 0, nx - 1);
    const int k = std::clamp(int((x.z() + half.z()) / d), 0, nz - 1);
    const float cx = -half.x() + (float(i) + 0.5f) * d, cz = -half.z() + (float(k) + 0.5f) * d;
    if (std::max(std::abs(cx), std::abs(cz)) < keep_out || x.y() < bottom || x.y() > top) continue;
    const double y = x.y(), p = pressure[n];
    sy += y, sp += p, syy += y * y, syp += y * p;
    ++fit.points;
  }
  const double m = double(fit.points), det = m * syy - sy * sy;
  if (fit.points < 2 || !(det > 1e-12 * m * m * d * d)) return {0, 0, fit.points};
  const double b = (m * syp - sy * sp) / det, a = (sp - b * sy) / m;  // p = a + b y
  fit.slope = -b;
  fit.zero = b != 0 ? -a / b : 0;
  return fit;
}

double mass_level(double fluid_mass, double rest_density, const Eigen::Vector3f& box_size,
                  double low, const std::function<double(double)>& submerged) {
  const double area = double(box_size.x()) * box_size.z();
  const double floor = -0.5 * box_size.y();
  const double water = fluid_mass / rest_density;
  double level = floor + water / area;
  for (int it = 0; it < 20; ++it)
    level = floor + (water + submerged(std::max(0.0, level - low))) / area;
  return level;
}

}  // namespace sph::report
