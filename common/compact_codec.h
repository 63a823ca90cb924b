// Compact particle arrays for slow links (docs/design.md, Protocol, "Compact frames"): positions
// quantized on a grid fixed to the box, speeds quantized against the frame's largest speed, both
// delta-coded along the particle order and compressed with zstd. Plain arrays in, plain arrays out:
// the server encodes from its particle arrays, clients decode into the float32 layout the plain
// topics carry, so a viewer draws either form the same way.
//
// Positions, encode:
//   1. into the box frame (inverse of the box orientation; the box centre is the world origin),
//      shifted by half the box so that a coordinate runs over [0, size];
//   2. q = round(c / step), clamped to [0, round(size / step)]; step is the same on all three
//      axes and at least size / 65535 so that q fits 16 bits. A particle on a wall lands on the
//      grid's first or last value exactly;
//   3. q minus the previous particle's q, modulo 2^16, zigzag-mapped (small steps of either sign
//      become small numbers). The simulation sorts particles by grid cell every step, so
//      neighbours in the array are neighbours in space and these differences are short;
//   4. byte planes (every low byte of x, then every high byte of x, then y, then z): the high
//      bytes are mostly zero and compress to almost nothing;
//   5. one zstd frame (its header records the decoded size).
// Decoding reverses each stage. The error of a decoded coordinate is at most step / 2 in the box
// frame, so at most sqrt(3) * step / 2 in any world direction, plus float rounding.
//
// Speeds: q = round(255 * s / s_max) in 8 bits, differences modulo 256, then zstd: the error is at
// most s_max / 510 (a colour ramp has fewer visible levels than 256).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sph::net {

// The box the positions are quantized against: edge lengths (m) and orientation [w, x, y, z]
// (world from box frame), as the frames carry them.
struct BoxFrame {
  float size[3] = {1, 1, 1};
  float orientation[4] = {1, 0, 0, 0};
};

// The grid step for a box and particle spacing: spacing / kStepsPerSpacing, but never finer than
// the 16-bit limit (largest edge / 65535). 64 steps per spacing put the largest error at 1/128 of
// the spacing (1/64 of a particle's drawn radius), below a pixel unless one particle covers more
// than ~60 pixels; a finer grid would cost bits in every difference for nothing a viewer can show.
inline constexpr float kStepsPerSpacing = 64;
float position_step(const BoxFrame& box, float spacing);

// zstd level for both arrays: the fastest of the standard levels, since encoding runs on the
// simulation thread (bytes and times per level: README, "Compact frames").
inline constexpr int kCompactZstdLevel = 1;

// Encodes n positions (3n floats, world frame) with grid step `step` (> 0; raised to the 16-bit
// limit if finer). Returns the compressed bytes.
std::string encode_positions(std::span<const float> xyz, const BoxFrame& box, float step);
// Decodes into `xyz` (3n floats, world frame). Returns an error message naming what was wrong
// (`what`: the array's name in it) and leaves `xyz` empty, for bytes that are not a zstd frame,
// decode to another size than n points need, or a step or box that is not positive and finite.
std::optional<std::string> decode_positions(std::string_view bytes, std::size_t n,
                                            const BoxFrame& box, float step,
                                            std::vector<float>& xyz,
                                            std::string_view what = "positions");

// Speeds (n values, m/s, non-negative). `max_speed` receives the range used (the largest value,
// 0 when all are 0 or n is 0).
std::string encode_speeds(std::span<const float> speed, float& max_speed);
std::optional<std::string> decode_speeds(std::string_view bytes, std::size_t n, float max_speed,
                                         std::vector<float>& speed);

// Largest error of a decoded position along any world axis for `step` (what tests and netbench
// check against): sqrt(3) * step / 2 plus float rounding at the box's scale.
float position_error_bound(const BoxFrame& box, float step);

// --- Meshes --------------------------------------------------------------------------------------
// Vertices go through encode_positions (the grid fixed to the box; the mesher emits vertices block
// by block, so consecutive vertices are close and their differences short).
//
// Normals: the octahedral map (Meyer, Sorkine-Hornung et al. 2010, "On floating-point normal
// vectors"; compared with other layouts by Cigolle, Donow, Evangelakos, Mara, McGuire & Sharpe
// 2014, "A Survey of Efficient Representations for Independent Unit Vectors", JCGT 3(2)): the unit
// sphere projected onto the octahedron |x| + |y| + |z| = 1, its lower half folded over the upper,
// gives a point of the square [-1, 1]^2, stored as two signed 16-bit values (q = round(32767 u)).
// Then the same differences, byte planes and zstd frame as positions. The decoded normal is unit
// length within float rounding and within kNormalErrorBound radians of the encoded one.
inline constexpr float kNormalErrorBound = 1e-4f;
void oct_encode(const float n[3], std::int16_t out[2]);
void oct_decode(const std::int16_t in[2], float n[3]);
std::string encode_normals(std::span<const float> xyz);
// Refuses bytes that are not a zstd frame of n normals.
std::optional<std::string> decode_normals(std::string_view bytes, std::size_t n,
                                          std::vector<float>& xyz);

// Triangle indices: each index minus the one before it (triangles use vertices made just before
// them, so the differences are small), zigzag-mapped to 32 bits, four byte planes, zstd. Decoding
// refuses an index that names no vertex (>= vertex_count).
std::string encode_indices(std::span<const std::uint32_t> indices);
std::optional<std::string> decode_indices(std::string_view bytes, std::size_t count,
                                          std::size_t vertex_count,
                                          std::vector<std::uint32_t>& indices);

}  // namespace sph::net
