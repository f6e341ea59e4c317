// Shared test fixtures: chains of every size and parity, seeded.
#pragma once

#include "kinematics/chain.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <string>

namespace symdock::testing {

/// The paper's Table 1 four-link model (docs/physics.md §13); com_from_a measured from end A's side.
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

/// Mass distributions of the workspace and singularity tests.
/// Table1: the paper's four links (docs/physics.md §13), tiled cyclically for other n.
/// Random: a seeded symmetric chain perturbed by ~2 % per link (nearly symmetric).
/// Concentrated: even n >= 4: all mass in the middle pair with its CoM at the pair's outer ends
/// (s_N = 0, so M_N = 0: flat top); n = 2: CoM near the outer ends (M_1 = 0.05, slender);
/// odd: a heavy middle link.
enum class Dist { Homogeneous, Table1, Random, Concentrated };

inline const char* distName(Dist d) {
  switch (d) {
    case Dist::Homogeneous: return "Homogeneous";
    case Dist::Table1: return "Table1";
    case Dist::Random: return "Random";
    case Dist::Concentrated: return "Concentrated";
  }
  return "?";
}

inline ChainModel makeChain(int n, Dist d, std::uint64_t seed) {
  ChainModel chain;
  chain.links.resize(static_cast<std::size_t>(n));
  auto at = [&](int k) -> Link& { return chain.links[static_cast<std::size_t>(k)]; };
  switch (d) {
    case Dist::Homogeneous:
      for (int k = 0; k < n; ++k) at(k) = Link{0.3, 1.0, 0.0075, 0.5, 0.02};
      break;
    case Dist::Table1: {
      const ChainModel t = table1Chain();
      for (int k = 0; k < n; ++k) at(k) = t.links[static_cast<std::size_t>(k % 4)];
      break;
    }
    case Dist::Random: {
      std::mt19937_64 rng(seed + static_cast<unsigned>(n));
      std::uniform_real_distribution<double> U(0.0, 1.0);
      for (int k = 0; k < (n + 1) / 2; ++k) {
        const double l = 0.15 + 0.3 * U(rng), m = 0.3 + 1.7 * U(rng), I = m * l * l / 12.0 * (0.8 + 0.4 * U(rng));
        const double a = (2 * k + 1 == n) ? 0.5 : 0.25 + 0.5 * U(rng);
        auto jitter = [&](double v) { return v * (1.0 + 0.02 * (2.0 * U(rng) - 1.0)); };
        at(k) = Link{jitter(l), jitter(m), jitter(I), std::clamp(a + 0.01 * (2.0 * U(rng) - 1.0), 0.0, 1.0), 0.02};
        if (n - 1 - k != k) {
          at(n - 1 - k) = Link{jitter(l), jitter(m), jitter(I), std::clamp(1.0 - a + 0.01 * (2.0 * U(rng) - 1.0), 0.0, 1.0), 0.02};
        }
      }
      break;
    }
    case Dist::Concentrated:
      for (int k = 0; k < n; ++k) at(k) = Link{0.3, 0.05, 0.0004, 0.5, 0.02};
      if (n == 2) {
        at(0) = Link{0.3, 1.0, 0.0075, 0.05, 0.02};
        at(1) = Link{0.3, 1.0, 0.0075, 0.95, 0.02};
      } else if (n % 2 == 0) {
        at(n / 2 - 1) = Link{0.3, 1.0, 0.0075, 0.0, 0.02};
        at(n / 2) = Link{0.3, 1.0, 0.0075, 1.0, 0.02};
      } else {
        at(n / 2) = Link{0.3, 2.0, 0.015, 0.5, 0.02};
      }
      break;
  }
  return chain;
}

}  // namespace symdock::testing
