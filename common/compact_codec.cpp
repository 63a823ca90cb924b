#include "compact_codec.h"

#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

namespace sph::net {

namespace {

constexpr float kMaxQuant = 65535.0f;

// Rotation matrix (world from box) of a unit quaternion [w, x, y, z]; identity when the
// quaternion is not finite or has no length (what the viewer does with such a frame).
struct Rotation {
  float m[3][3];
};

Rotation rotation_of(const float wxyz[4]) {
  double w = wxyz[0], x = wxyz[1], y = wxyz[2], z = wxyz[3];
  const double norm = std::sqrt(w * w + x * x + y * y + z * z);
  Rotation r{};
  if (!std::isfinite(norm) || norm < 1e-6) {
    for (int i = 0; i < 3; ++i) r.m[i][i] = 1;
    return r;
  }
  w /= norm, x /= norm, y /= norm, z /= norm;
  r.m[0][0] = static_cast<float>(1 - 2 * (y * y + z * z));
  r.m[0][1] = static_cast<float>(2 * (x * y - w * z));
  r.m[0][2] = static_cast<float>(2 * (x * z + w * y));
  r.m[1][0] = static_cast<float>(2 * (x * y + w * z));
  r.m[1][1] = static_cast<float>(1 - 2 * (x * x + z * z));
  r.m[1][2] = static_cast<float>(2 * (y * z - w * x));
  r.m[2][0] = static_cast<float>(2 * (x * z - w * y));
  r.m[2][1] = static_cast<float>(2 * (y * z + w * x));
  r.m[2][2] = static_cast<float>(1 - 2 * (x * x + y * y));
  return r;
}

float largest_edge(const BoxFrame& box) {
  return std::max({box.size[0], box.size[1], box.size[2]});
}

bool box_ok(const BoxFrame& box) {
  for (float s : box.size)
    if (!(std::isfinite(s) && s > 0)) return false;
  for (float q : box.orientation)
    if (!std::isfinite(q)) return false;
  return true;
}

float clamp_step(const BoxFrame& box, float step) {
  return std::max(step, largest_edge(box) / kMaxQuant);
}

std::uint16_t zigzag16(std::uint16_t d) {
  const auto s = static_cast<std::int16_t>(d);
  return static_cast<std::uint16_t>((static_cast<std::uint32_t>(s) << 1) ^
                                    static_cast<std::uint32_t>(s >> 15));
}
std::uint16_t unzigzag16(std::uint16_t z) {
  return static_cast<std::uint16_t>((z >> 1) ^ (0u - (z & 1u)));
}
std::uint8_t zigzag8(std::uint8_t d) {
  const auto s = static_cast<std::int8_t>(d);
  return static_cast<std::uint8_t>((static_cast<std::uint32_t>(s) << 1) ^
                                   static_cast<std::uint32_t>(s >> 7));
}
std::uint8_t unzigzag8(std::uint8_t z) {
  return static_cast<std::uint8_t>((z >> 1) ^ (0u - (z & 1u)));
}

// One compression context per thread, kept between frames (zstd's allocation is the cost of a
// small frame otherwise).
std::string compress(const std::string& raw) {
  thread_local std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> cctx(ZSTD_createCCtx(),
                                                                         &ZSTD_freeCCtx);
  std::string out(ZSTD_compressBound(raw.size()), '\0');
  const std::size_t n = ZSTD_compressCCtx(cctx.get(), out.data(), out.size(), raw.data(),
                                          raw.size(), kCompactZstdLevel);
  if (ZSTD_isError(n)) return {};  // cannot happen with a bound-sized buffer
  out.resize(n);
  return out;
}

// Decompresses a frame that must decode to exactly `expected` bytes.
std::optional<std::string> decompress(std::string_view what, std::string_view bytes,
                                      std::size_t expected, std::string& raw) {
  const unsigned long long size = ZSTD_getFrameContentSize(bytes.data(), bytes.size());
  if (size == ZSTD_CONTENTSIZE_ERROR)
    return std::string(what) + ": " + std::to_string(bytes.size()) +
           " bytes that are not a zstd frame";
  if (size == ZSTD_CONTENTSIZE_UNKNOWN)
    return std::string(what) + ": zstd frame without its decoded size";
  if (size != expected)
    return std::string(what) + ": zstd frame decodes to " + std::to_string(size) +
           " bytes, expected " + std::to_string(expected);
  thread_local std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> dctx(ZSTD_createDCtx(),
                                                                         &ZSTD_freeDCtx);
  raw.resize(expected);
  const std::size_t n =
      ZSTD_decompressDCtx(dctx.get(), raw.data(), raw.size(), bytes.data(), bytes.size());
  if (ZSTD_isError(n))
    return std::string(what) + ": corrupt zstd frame (" + ZSTD_getErrorName(n) + ")";
  if (n != expected)
    return std::string(what) + ": zstd frame decoded to " + std::to_string(n) +
           " bytes, expected " + std::to_string(expected);
  return std::nullopt;
}

}  // namespace

float position_step(const BoxFrame& box, float spacing) {
  const float from_spacing = spacing > 0 && std::isfinite(spacing) ? spacing / kStepsPerSpacing : 0;
  return clamp_step(box, from_spacing);
}

float position_error_bound(const BoxFrame& box, float step) {
  const float s = clamp_step(box, step);
  // Float rounding of a coordinate of the box's size, through the rotation and back.
  const float rounding = 8 * std::numeric_limits<float>::epsilon() * largest_edge(box);
  return std::sqrt(3.0f) * 0.5f * s + rounding;
}

std::string encode_positions(std::span<const float> xyz, const BoxFrame& box, float step) {
  const std::size_t n = xyz.size() / 3;
  step = clamp_step(box, step);
  const Rotation r = rotation_of(box.orientation);
  float qmax[3], half[3];
  for (int k = 0; k < 3; ++k) {
    qmax[k] = std::min(kMaxQuant, std::round(box.size[k] / step));
    half[k] = 0.5f * box.size[k];
  }
  const float inv = 1.0f / step;
  std::string raw(n * 6, '\0');
  auto* planes = reinterpret_cast<std::uint8_t*>(raw.data());
  std::uint16_t prev[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = &xyz[3 * i];
    for (int k = 0; k < 3; ++k) {
      // Box frame = transpose(R) * world.
      const float c = r.m[0][k] * p[0] + r.m[1][k] * p[1] + r.m[2][k] * p[2] + half[k];
      float q = std::round(c * inv);
      q = std::clamp(q, 0.0f, qmax[k]);  // a NaN passes the clamp and becomes 0 here
      const auto value = static_cast<std::uint16_t>(q >= 0 ? q : 0);
      const std::uint16_t z = zigzag16(static_cast<std::uint16_t>(value - prev[k]));
      prev[k] = value;
      planes[(2 * k) * n + i] = static_cast<std::uint8_t>(z & 0xff);
      planes[(2 * k + 1) * n + i] = static_cast<std::uint8_t>(z >> 8);
    }
  }
  return compress(raw);
}

std::optional<std::string> decode_positions(std::string_view bytes, std::size_t n,
                                            const BoxFrame& box, float step,
                                            std::vector<float>& xyz, std::string_view what) {
  xyz.clear();
  const std::string name(what);
  if (!box_ok(box)) return name + ": box size or orientation not positive finite";
  if (!(std::isfinite(step) && step > 0))
    return name + ": grid step " + std::to_string(step) + " is not positive finite";
  if (n > std::numeric_limits<std::size_t>::max() / 6) return name + ": count too large";
  std::string raw;
  if (auto err = decompress(what, bytes, n * 6, raw)) return err;
  step = clamp_step(box, step);
  const Rotation r = rotation_of(box.orientation);
  float half[3];
  for (int k = 0; k < 3; ++k) half[k] = 0.5f * box.size[k];
  const auto* planes = reinterpret_cast<const std::uint8_t*>(raw.data());
  xyz.resize(3 * n);
  std::uint16_t prev[3] = {0, 0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    float c[3];
    for (int k = 0; k < 3; ++k) {
      const auto z =
          static_cast<std::uint16_t>(planes[(2 * k) * n + i] | (planes[(2 * k + 1) * n + i] << 8));
      prev[k] = static_cast<std::uint16_t>(prev[k] + unzigzag16(z));
      c[k] = prev[k] * step - half[k];
    }
    for (int j = 0; j < 3; ++j)
      xyz[3 * i + j] = r.m[j][0] * c[0] + r.m[j][1] * c[1] + r.m[j][2] * c[2];
  }
  return std::nullopt;
}

void oct_encode(const float n[3], std::int16_t out[2]) {
  const float l1 = std::abs(n[0]) + std::abs(n[1]) + std::abs(n[2]);
  float u = 0, v = 0;
  if (std::isfinite(l1) && l1 > 0) {
    u = n[0] / l1;
    v = n[1] / l1;
    if (n[2] < 0) {  // the lower half folded over the upper
      const float fu = (1 - std::abs(v)) * (u >= 0 ? 1.0f : -1.0f);
      const float fv = (1 - std::abs(u)) * (v >= 0 ? 1.0f : -1.0f);
      u = fu;
      v = fv;
    }
  }
  out[0] = static_cast<std::int16_t>(std::round(std::clamp(u, -1.0f, 1.0f) * 32767.0f));
  out[1] = static_cast<std::int16_t>(std::round(std::clamp(v, -1.0f, 1.0f) * 32767.0f));
}

void oct_decode(const std::int16_t in[2], float n[3]) {
  float u = std::max(in[0] / 32767.0f, -1.0f), v = std::max(in[1] / 32767.0f, -1.0f);
  const float z = 1 - std::abs(u) - std::abs(v);
  if (z < 0) {
    const float fu = (1 - std::abs(v)) * (u >= 0 ? 1.0f : -1.0f);
    const float fv = (1 - std::abs(u)) * (v >= 0 ? 1.0f : -1.0f);
    u = fu;
    v = fv;
  }
  const float len = std::sqrt(u * u + v * v + z * z);  // >= 1/sqrt(3) on the octahedron
  n[0] = u / len;
  n[1] = v / len;
  n[2] = z / len;
}

std::string encode_normals(std::span<const float> xyz) {
  const std::size_t n = xyz.size() / 3;
  std::string raw(n * 4, '\0');
  auto* planes = reinterpret_cast<std::uint8_t*>(raw.data());
  std::uint16_t prev[2] = {0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    std::int16_t q[2];
    oct_encode(&xyz[3 * i], q);
    for (int k = 0; k < 2; ++k) {
      const auto value = static_cast<std::uint16_t>(q[k]);
      const std::uint16_t z = zigzag16(static_cast<std::uint16_t>(value - prev[k]));
      prev[k] = value;
      planes[(2 * k) * n + i] = static_cast<std::uint8_t>(z & 0xff);
      planes[(2 * k + 1) * n + i] = static_cast<std::uint8_t>(z >> 8);
    }
  }
  return compress(raw);
}

std::optional<std::string> decode_normals(std::string_view bytes, std::size_t n,
                                          std::vector<float>& xyz) {
  xyz.clear();
  if (n > std::numeric_limits<std::size_t>::max() / 12)
    return std::string("normals: vertex count too large");
  std::string raw;
  if (auto err = decompress("normals", bytes, n * 4, raw)) return err;
  const auto* planes = reinterpret_cast<const std::uint8_t*>(raw.data());
  xyz.resize(3 * n);
  std::uint16_t prev[2] = {0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    std::int16_t q[2];
    for (int k = 0; k < 2; ++k) {
      const auto z =
          static_cast<std::uint16_t>(planes[(2 * k) * n + i] | (planes[(2 * k + 1) * n + i] << 8));
      prev[k] = static_cast<std::uint16_t>(prev[k] + unzigzag16(z));
      q[k] = static_cast<std::int16_t>(prev[k]);
    }
    oct_decode(q, &xyz[3 * i]);
  }
  return std::nullopt;
}

std::string encode_indices(std::span<const std::uint32_t> indices) {
  const std::size_t n = indices.size();
  std::string raw(n * 4, '\0');
  auto* planes = reinterpret_cast<std::uint8_t*>(raw.data());
  std::uint32_t prev = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto d = static_cast<std::int32_t>(indices[i] - prev);
    const std::uint32_t z =
        (static_cast<std::uint32_t>(d) << 1) ^ static_cast<std::uint32_t>(d >> 31);
    prev = indices[i];
    for (int b = 0; b < 4; ++b) planes[b * n + i] = static_cast<std::uint8_t>(z >> (8 * b));
  }
  return compress(raw);
}

std::optional<std::string> decode_indices(std::string_view bytes, std::size_t count,
                                          std::size_t vertex_count,
                                          std::vector<std::uint32_t>& indices) {
  indices.clear();
  if (count > std::numeric_limits<std::size_t>::max() / 4)
    return std::string("indices: count too large");
  std::string raw;
  if (auto err = decompress("indices", bytes, count * 4, raw)) return err;
  const auto* planes = reinterpret_cast<const std::uint8_t*>(raw.data());
  indices.resize(count);
  std::uint32_t prev = 0;
  for (std::size_t i = 0; i < count; ++i) {
    std::uint32_t z = 0;
    for (int b = 0; b < 4; ++b) z |= static_cast<std::uint32_t>(planes[b * count + i]) << (8 * b);
    prev += (z >> 1) ^ (0u - (z & 1u));
    if (prev >= vertex_count) {
      indices.clear();
      return "indices: index " + std::to_string(prev) + " at " + std::to_string(i) +
             " names no vertex (" + std::to_string(vertex_count) + " vertices)";
    }
    indices[i] = prev;
  }
  return std::nullopt;
}

std::string encode_speeds(std::span<const float> speed, float& max_speed) {
  max_speed = 0;
  for (float s : speed)
    if (std::isfinite(s)) max_speed = std::max(max_speed, s);
  const float scale = max_speed > 0 ? 255.0f / max_speed : 0.0f;
  std::string raw(speed.size(), '\0');
  std::uint8_t prev = 0;
  for (std::size_t i = 0; i < speed.size(); ++i) {
    const float s = std::isfinite(speed[i]) ? speed[i] : 0.0f;
    const auto q = static_cast<std::uint8_t>(std::clamp(std::round(s * scale), 0.0f, 255.0f));
    raw[i] = static_cast<char>(zigzag8(static_cast<std::uint8_t>(q - prev)));
    prev = q;
  }
  return compress(raw);
}

std::optional<std::string> decode_speeds(std::string_view bytes, std::size_t n, float max_speed,
                                         std::vector<float>& speed) {
  speed.clear();
  if (!(std::isfinite(max_speed) && max_speed >= 0))
    return "speed: range " + std::to_string(max_speed) + " is not finite and non-negative";
  std::string raw;
  if (auto err = decompress("speed", bytes, n, raw)) return err;
  speed.resize(n);
  const float scale = max_speed / 255.0f;
  std::uint8_t prev = 0;
  for (std::size_t i = 0; i < n; ++i) {
    prev = static_cast<std::uint8_t>(prev + unzigzag8(static_cast<std::uint8_t>(raw[i])));
    speed[i] = prev * scale;
  }
  return std::nullopt;
}

}  // namespace sph::net
