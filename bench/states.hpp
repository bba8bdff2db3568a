/// @file
/// 1024 seeded random states (q, q̇, q̈) that the model benchmarks cycle
/// through, so the compiler cannot hoist the work out of the loop.
#pragma once

#include <cstdlib>
#include <vector>

namespace hosmo::bench {

template <class Vec>
struct States {
  std::vector<Vec> q, dq, ddq;
  States() {
    std::srand(1);
    for (int i = 0; i < 1024; ++i) {
      q.push_back(Vec::Random() * 3);
      dq.push_back(Vec::Random() * 2);
      ddq.push_back(Vec::Random() * 5);
    }
  }
};

}  // namespace hosmo::bench
