// sph-record-bench: the recording writer's cost per frame. Reads the particle frames of a
// recording (made by sph-server --record at the size of interest) and writes them again with each
// zstd level given, timing every append (compression + write to the page cache, what the server's
// recorder thread does per frame). Prints bytes per frame and min / median / max ms per frame.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "recording.h"
#include "topics.h"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: sph-record-bench RECORDING OUT_FILE [ZSTD_LEVEL...]\n";
    return 2;
  }
  std::vector<int> levels;
  for (int i = 3; i < argc; ++i) levels.push_back(std::stoi(argv[i]));
  if (levels.empty()) levels = {0, 1, 3};
  try {
    const sph::rec::RecordingReader in(argv[1]);
    std::vector<std::string> frames;
    for (std::size_t i = 0; i < in.records().size(); ++i)
      if (in.records()[i].topic == sph::net::kTopicParticlesSpeed) frames.push_back(in.read(i));
    if (frames.empty()) throw std::runtime_error("no particle frames in the recording");
    std::printf("%zu frames of %zu bytes\n", frames.size(), frames.front().size());
    for (int level : levels) {
      std::vector<double> ms;
      sph::rec::RecordingWriter out(argv[2], {.zstd_level = level});
      for (const std::string& f : frames) {
        const auto t0 = std::chrono::steady_clock::now();
        if (out.append(sph::net::kTopicParticlesSpeed, f, 0) != sph::rec::AppendStatus::ok)
          throw std::runtime_error(out.error());
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
      }
      out.close();
      std::sort(ms.begin(), ms.end());
      std::printf("zstd %d: %.0f bytes/frame (%.3f of raw), append ms min %.3f median %.3f max %.3f\n",
                  level, double(std::filesystem::file_size(argv[2])) / frames.size(),
                  double(std::filesystem::file_size(argv[2])) / out.raw_bytes(), ms.front(),
                  ms[ms.size() / 2], ms.back());
    }
  } catch (const std::exception& e) {
    std::cerr << "sph-record-bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
