#include "pass_times.h"

#include <algorithm>

namespace sph::viewer {

void PassTimes::add(const std::string& pass, double ms) {
  auto [it, fresh] = samples_.try_emplace(pass);
  if (fresh) order_.push_back(pass);
  it->second.push_back(ms);
}

std::vector<PassSummary> PassTimes::summary() const {
  std::vector<PassSummary> out;
  for (const auto& pass : order_) {
    std::vector<double> v = samples_.at(pass);
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    const double median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    out.push_back({pass, n, v.front(), median, v.back()});
  }
  return out;
}

}  // namespace sph::viewer
