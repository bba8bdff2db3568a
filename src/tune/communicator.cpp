/// @file
/// Communicator helpers: the error check and the split of runs over ranks.
#include "hosmo/tune/communicator.hpp"

#include <algorithm>
#include <numeric>

#include "hosmo/core/error.hpp"

namespace hosmo {

void Communicator::check(const std::string& error) {
  if (size() == 1) {
    if (!error.empty()) throw InputError(error);
    return;
  }
  Eigen::VectorXd flag(1);
  flag(0) = error.empty() ? 0.0 : 1.0;
  max(flag);
  if (flag(0) == 0.0) return;
  for (const std::string& e : all_gather(error))
    if (!e.empty()) throw InputError(e);
}

Communicator& local_communicator() {
  static LocalCommunicator c;
  return c;
}

std::vector<long> owned_runs(const std::vector<long>& weights, int rank, int ranks) {
  const long n = static_cast<long>(weights.size());
  std::vector<long> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0L);
  // Longest first, then by index: a stable order of the costs alone.
  std::stable_sort(order.begin(), order.end(), [&](long a, long b) {
    return weights[static_cast<std::size_t>(a)] > weights[static_cast<std::size_t>(b)];
  });
  std::vector<long> load(static_cast<std::size_t>(std::max(1, ranks)), 0);
  std::vector<long> mine;
  for (long i : order) {
    const auto r = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    load[static_cast<std::size_t>(r)] += std::max(1L, weights[static_cast<std::size_t>(i)]);
    if (r == rank) mine.push_back(i);
  }
  std::sort(mine.begin(), mine.end());
  return mine;
}

}  // namespace hosmo
