// Per-pass frame times for --pass-times: the renderer reports how long each pass of a frame took
// (measured on the CPU around glFinish, so each pass's GPU work is inside its own interval) and
// the viewer prints the minimum, median and maximum of each over the frames it drew.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace sph::viewer {

struct PassSummary {
  std::string pass;
  std::size_t frames = 0;
  double min_ms = 0, median_ms = 0, max_ms = 0;
};

class PassTimes {
 public:
  void add(const std::string& pass, double ms);
  // In the order the passes were first reported.
  std::vector<PassSummary> summary() const;
  bool empty() const { return order_.empty(); }

 private:
  std::vector<std::string> order_;
  std::map<std::string, std::vector<double>> samples_;
};

}  // namespace sph::viewer
