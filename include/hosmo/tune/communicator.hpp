/// @file
/// The processes a tuning is spread over (docs/campaigns.md).  A tuning's
/// runs are divided among the ranks of a Communicator; every rank follows
/// the same optimiser path, replays its own runs, and the ranks exchange
/// only small per-run summaries (peaks by an exact maximum, scores gathered
/// in run order), so the result is byte-identical for any rank count.
///
/// The tune layer knows this interface only: the MPI implementation lives in
/// the command-line program (apps/hosmo/mpi_communicator.cpp), and the
/// library is built and used without MPI.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace hosmo {

class Communicator {
 public:
  virtual ~Communicator() = default;
  [[nodiscard]] virtual int rank() const noexcept = 0;
  [[nodiscard]] virtual int size() const noexcept = 0;
  /// Element-wise maximum over the ranks, in place (exact: the result does
  /// not depend on the order of the ranks).
  virtual void max(Eigen::VectorXd& v) = 0;
  /// Every rank's bytes, in rank order, on every rank.
  virtual std::vector<std::string> all_gather(const std::string& bytes) = 0;
  /// Rank 0's bytes on every rank.
  virtual void broadcast(std::string& bytes) = 0;
  /// The ranks of equal `color`, ordered by this rank: a communicator of
  /// their own (collective: every rank calls it).
  virtual std::unique_ptr<Communicator> split(int color) = 0;
  /// Wall time spent in this communicator's collectives so far (s): the
  /// message passing plus the wait for slower ranks.
  [[nodiscard]] virtual double collective_seconds() const noexcept { return 0.0; }

  /// Collective: throws on every rank when any rank passes an error, with
  /// the message of the lowest such rank.  A rank's failure inside a
  /// distributed step becomes the same failure everywhere, instead of a
  /// rank waiting forever for a message that never comes.
  void check(const std::string& error);
};

/// What a process's floating-point results depend on besides hosmo's code,
/// as one line: the width of Eigen's vectors (the order of its sums) and a
/// hash of the libm functions hosmo calls (sin, cos, tan, exp, log, tanh,
/// atan2, pow, log10) and those others that glibc has CPU-specific code
/// for (atan, asin, acos, log2, expm1, log1p: Ceres and NLopt may call
/// them) over 16384 arguments.  glibc picks those functions' code by
/// the CPU: with FMA and without, about one sin/cos result in 700 differs in
/// its last bit, and the hash tells the two apart.
std::string numerics_fingerprint();

/// Collective: throws std::runtime_error on every rank, with the same
/// message, when any rank's `numerics` (its build and numerics_fingerprint())
/// differs from rank 0's; the message names each rank by its `where` (its
/// host).  A tune spread over such ranks would depend on which rank replays
/// which run: it would not be one process's bytes.
void check_same_numerics(Communicator& comm, const std::string& numerics, const std::string& where);

/// One process: every collective is the identity.
class LocalCommunicator final : public Communicator {
 public:
  [[nodiscard]] int rank() const noexcept override { return 0; }
  [[nodiscard]] int size() const noexcept override { return 1; }
  void max(Eigen::VectorXd&) override {}
  std::vector<std::string> all_gather(const std::string& bytes) override { return {bytes}; }
  void broadcast(std::string&) override {}
  std::unique_ptr<Communicator> split(int) override {
    return std::make_unique<LocalCommunicator>();
  }
};

/// The shared one-process communicator (the default of the tune layer).
Communicator& local_communicator();

/// The runs of `weights` (a cost per run: its samples) owned by `rank` of
/// `ranks`: runs are dealt in order of decreasing cost to the rank with the
/// least cost so far (ties to the lowest rank), so the split depends only on
/// the costs.  Returns the owned indices in increasing order.
std::vector<long> owned_runs(const std::vector<long>& weights, int rank, int ranks);

}  // namespace hosmo
