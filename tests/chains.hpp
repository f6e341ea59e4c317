// Shared test fixtures: chains of every size and parity, seeded.
#pragma once

#include "kinematics/chain.hpp"

#include <cstdint>
#include <random>
#include <string>

namespace symdock::testing {

/// The paper's Table 1 four-link model (SPEC §8); com_from_a measured from end A's side.
inline ChainModel table1Chain() {
  ChainModel chain;
  chain.links = {{0.3, 1.235, 0.0272, 0.410, 0.02},
                 {0.3, 1.011, 0.0232, 0.500, 0.02},
                 {0.3, 1.168, 0.0255, 0.500, 0.02},
                 {0.3, 1.182, 0.0263, 0.573, 0.02}};
  return chain;
}

inline ChainModel homogeneousChain(int n, double length = 0.25, double mass = 1.0) {
  ChainModel chain;
  chain.links.assign(static_cast<std::size_t>(n), Link{length, mass, mass * length * length / 12.0, 0.5, 0.01});
  return chain;
}

/// A random chain; `asymmetry` = relative spread between mirrored links (0 = exactly symmetric).
inline ChainModel randomChain(int n, std::uint64_t seed, double asymmetry) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  ChainModel chain;
  chain.links.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < (n + 1) / 2; ++i) {
    const double l = 0.1 + 0.3 * U(rng), m = 0.5 + 1.5 * U(rng);
    const double I = m * l * l * (0.05 + 0.1 * U(rng)), a = 0.2 + 0.6 * U(rng);
    const int j = n - 1 - i;
    auto jitter = [&] { return 1.0 + asymmetry * (2.0 * U(rng) - 1.0); };
    if (i == j) {  // middle link of an odd chain
      chain.links[static_cast<std::size_t>(i)] = Link{l, m, I, 0.5 + 0.1 * asymmetry * (2.0 * U(rng) - 1.0), 0.01};
    } else {
      chain.links[static_cast<std::size_t>(i)] = Link{l, m, I, a, 0.01};
      chain.links[static_cast<std::size_t>(j)] =
          Link{l * jitter(), m * jitter(), I * jitter(), 1.0 - a + 0.1 * asymmetry * (2.0 * U(rng) - 1.0), 0.01};
    }
  }
  return chain;
}

}  // namespace symdock::testing
