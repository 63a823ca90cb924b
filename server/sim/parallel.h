// When a per-particle loop of the simulation library runs on more than one thread.
#pragma once

#include <cstddef>

namespace sph {

// A loop over this many entries or fewer runs on the calling thread (OpenMP `if (n >
// kParallelAbove)`): a pass over the pair lists costs about 10 ns a particle, and below this a
// parallel region's start and barrier cost more than the pass. The per-particle loops outside
// the pair passes used 20000 until the built-in scene (19,968 particles) showed that one core
// writing what two read then costs more than the region (docs/performance.md, "Each core reads
// the lists it wrote").
constexpr std::ptrdiff_t kParallelAbove = 4000;

}  // namespace sph
