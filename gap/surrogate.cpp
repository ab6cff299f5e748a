// Multilinear interpolation of soil-effect runs over a parameter grid (see surrogate.hpp).
#include "gap/surrogate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace auger::gap {

SurrogateSimulator::SurrogateSimulator(CaseSimulator& inner,
                                       const std::vector<std::shared_ptr<const Effect>>& effects,
                                       int levels)
    : inner_(inner), levels_(levels) {
  if (levels < 2)
    throw InputError(
        fmt::format("gap.surrogate.levels = {}: expected 0 (off) or at least 2", levels));
  for (const auto& e : effects) {
    if (e->post_processing()) continue;
    Grid g;
    for (const auto& p : e->parameters()) {
      g.keys.push_back(p.config_key);
      g.lower.push_back(p.lower);
      g.upper.push_back(p.upper);
    }
    grids_.push_back(std::move(g));
  }
}

const Signals& SurrogateSimulator::node(const CaseConditions& c, const Grid& g,
                                        const std::vector<int>& index) {
  EffectSettings s;
  std::string key = fmt::format("{:.17g} {:.17g}", c.speed_rpm, c.feed_m_s);
  for (std::size_t d = 0; d < g.keys.size(); ++d) {
    const double v = g.lower[d] + (g.upper[d] - g.lower[d]) * index[d] / (levels_ - 1);
    s.values[g.keys[d]] = v;
    key += fmt::format(" {}={:.17g}", g.keys[d], v);
  }
  auto it = nodes_.find(key);
  if (it == nodes_.end()) {
    it = nodes_.emplace(key, inner_.simulate(c, s)).first;
    ++node_runs_;
  }
  return it->second;
}

Signals SurrogateSimulator::simulate(const CaseConditions& c, const EffectSettings& settings) {
  const Grid* grid = nullptr;
  if (!settings.values.empty() && settings.realisation == 0) {
    for (const Grid& g : grids_) {
      if (g.keys.size() != settings.values.size()) continue;
      if (std::all_of(g.keys.begin(), g.keys.end(),
                      [&](const std::string& k) { return settings.has(k); }))
        grid = &g;
    }
  }
  if (grid == nullptr) {
    ++exact_runs_;
    return inner_.simulate(c, settings);
  }
  ++interpolations_;
  const std::size_t dims = grid->keys.size();
  // Cell and weight per dimension (values clamped to the bounds).
  std::vector<int> cell(dims);
  std::vector<double> frac(dims);
  for (std::size_t d = 0; d < dims; ++d) {
    const double span = grid->upper[d] - grid->lower[d];
    double u = span > 0.0
                   ? (settings.values.at(grid->keys[d]) - grid->lower[d]) / span * (levels_ - 1)
                   : 0.0;
    u = std::clamp(u, 0.0, static_cast<double>(levels_ - 1));
    cell[d] = std::min(static_cast<int>(std::floor(u)), levels_ - 2);
    frac[d] = u - cell[d];
  }
  Signals out;
  bool first = true;
  for (unsigned corner = 0; corner < (1u << dims); ++corner) {
    double w = 1.0;
    std::vector<int> index(dims);
    for (std::size_t d = 0; d < dims; ++d) {
      const bool up = (corner >> d) & 1u;
      index[d] = cell[d] + (up ? 1 : 0);
      w *= up ? frac[d] : 1.0 - frac[d];
    }
    if (w == 0.0) continue;  // a query on a node face needs no run of the far corners
    const Signals& n = node(c, *grid, index);
    if (first) {
      out.t_s = n.t_s;
      out.depth_m = n.depth_m;
      for (Signal sig : kAllSignals)
        signal_values(out, sig).assign(signal_values(n, sig).size(), 0.0);
      first = false;
    }
    for (Signal sig : kAllSignals) {
      auto& dst = signal_values(out, sig);
      if (dst.empty()) continue;
      const auto src = resample(n.t_s, signal_values(n, sig), out.t_s);
      if (src.size() != dst.size())
        throw RunError(
            fmt::format("gap surrogate: a node record lacks the {} signal", signal_name(sig)));
      for (std::size_t i = 0; i < dst.size(); ++i) dst[i] += w * src[i];
    }
  }
  return out;
}

}  // namespace auger::gap
