// The recovery test's plants (docs/sysid.md §6), shared with the learning-from-the-model benchmark:
// every fitted parameter of sim/plants/rigid.toml and the load-cell noise times (1 +- u), u uniform
// in [0.2, 0.5] and the sign random, from one seeded generator.
#pragma once

#include <cstdint>
#include <random>

#include "heave/sim/plant_file.hpp"
#include "heave/sysid/model.hpp"

namespace heave::sysid {

inline constexpr double kMinPerturbation = 0.2, kMaxPerturbation = 0.5;

inline sim::PlantConfig perturbed_plant(std::uint64_t seed) {
  sim::PlantConfig c = sim::shipped_plant(sim::Wing::Rigid);
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(kMinPerturbation, kMaxPerturbation);
  std::bernoulli_distribution up(0.5);
  for (const ParamInfo& p : param_table()) set(c, p.id, get(c, p.id) * (up(g) ? 1.0 + u(g) : 1.0 - u(g)));
  c.load_cell_noise_N *= up(g) ? 1.0 + u(g) : 1.0 - u(g);
  return c;
}

}  // namespace heave::sysid
