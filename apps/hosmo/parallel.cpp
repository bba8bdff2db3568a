/// @file
/// world(): Open MPI (or any MPI) behind the Communicator interface.
#include "parallel.hpp"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#ifdef HOSMO_WITH_MPI
// The C API only: MPI's deprecated C++ bindings stay out (they warn).
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>
#endif

namespace hosmo::cli {

bool launched_by_mpi() {
  // Open MPI's mpirun; PMIx (srun --mpi=pmix, Open MPI 4+); PMI-1/2 (srun
  // --mpi=pmi2, MPICH's mpiexec).
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

#ifdef HOSMO_WITH_MPI
namespace {

void ok(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator(MPI_Comm c, bool owned) : comm_(c), owned_(owned) {
    ok(MPI_Comm_rank(comm_, &rank_), "MPI_Comm_rank");
    ok(MPI_Comm_size(comm_, &size_), "MPI_Comm_size");
  }
  ~MpiCommunicator() override {
    if (owned_) MPI_Comm_free(&comm_);
  }
  MpiCommunicator(const MpiCommunicator&) = delete;
  MpiCommunicator& operator=(const MpiCommunicator&) = delete;
  [[nodiscard]] int rank() const noexcept override { return rank_; }
  [[nodiscard]] int size() const noexcept override { return size_; }
  [[nodiscard]] double collective_seconds() const noexcept override { return seconds_; }
  void max(Eigen::VectorXd& v) override {
    if (size_ == 1 || v.size() == 0) return;
    const Timer t(seconds_);
    ok(MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_MAX,
                     comm_),
       "MPI_Allreduce");
  }
  std::vector<std::string> all_gather(const std::string& bytes) override {
    if (size_ == 1) return {bytes};
    const Timer t(seconds_);
    if (bytes.size() > static_cast<std::size_t>(INT32_MAX))
      throw std::runtime_error("MPI: a message of more than 2 GiB");
    const int mine = static_cast<int>(bytes.size());
    std::vector<int> counts(static_cast<std::size_t>(size_)), at(counts.size());
    ok(MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_), "MPI_Allgather");
    long total = 0;
    for (std::size_t r = 0; r < counts.size(); ++r) {
      at[r] = static_cast<int>(total);
      total += counts[r];
    }
    if (total > INT32_MAX) throw std::runtime_error("MPI: gathered messages over 2 GiB");
    std::string all(static_cast<std::size_t>(total), '\0');
    ok(MPI_Allgatherv(bytes.data(), mine, MPI_CHAR, all.data(), counts.data(), at.data(), MPI_CHAR,
                      comm_),
       "MPI_Allgatherv");
    std::vector<std::string> out;
    for (std::size_t r = 0; r < counts.size(); ++r)
      out.push_back(
          all.substr(static_cast<std::size_t>(at[r]), static_cast<std::size_t>(counts[r])));
    return out;
  }
  void broadcast(std::string& bytes) override {
    if (size_ == 1) return;
    const Timer t(seconds_);
    long n = static_cast<long>(bytes.size());
    ok(MPI_Bcast(&n, 1, MPI_LONG, 0, comm_), "MPI_Bcast");
    if (n > INT32_MAX) throw std::runtime_error("MPI: a broadcast of more than 2 GiB");
    bytes.resize(static_cast<std::size_t>(n));
    ok(MPI_Bcast(bytes.data(), static_cast<int>(n), MPI_CHAR, 0, comm_), "MPI_Bcast");
  }
  std::unique_ptr<Communicator> split(int color) override {
    MPI_Comm c = MPI_COMM_NULL;
    ok(MPI_Comm_split(comm_, color, rank_, &c), "MPI_Comm_split");
    return std::make_unique<MpiCommunicator>(c, true);
  }

 private:
  /// Adds the wall time of its scope to `sum`.
  struct Timer {
    explicit Timer(double& sum) : sum_(sum), t0_(MPI_Wtime()) {}
    ~Timer() { sum_ += MPI_Wtime() - t0_; }
    Timer(const Timer&) = delete;
    Timer& operator=(const Timer&) = delete;
    double& sum_;
    double t0_;
  };
  MPI_Comm comm_;
  bool owned_;
  double seconds_ = 0;
  int rank_ = 0, size_ = 1;
};

std::unique_ptr<MpiCommunicator>& mpi_world() {
  static std::unique_ptr<MpiCommunicator> w;
  return w;
}

}  // namespace
#endif

Communicator& world() {
#ifdef HOSMO_WITH_MPI
  auto& w = mpi_world();
  if (w) return *w;
  if (launched_by_mpi()) {
    int provided = 0;
    // Worker threads compute only; MPI is called from the main thread.
    ok(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    w = std::make_unique<MpiCommunicator>(MPI_COMM_WORLD, false);
    // Every rank must compute what one process computes (docs/campaigns.md).
    char host[256] = {};
    if (::gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "?");
    check_same_numerics(*w, std::string("hosmo ") + HOSMO_VERSION + ", " + numerics_fingerprint(),
                        std::string("host ") + host);
    return *w;
  }
#endif
  return local_communicator();
}

bool secondary_rank() {
#ifdef HOSMO_WITH_MPI
  const auto& w = mpi_world();
  return w && w->rank() != 0;
#else
  return false;
#endif
}

void finalize_world() {
#ifdef HOSMO_WITH_MPI
  auto& w = mpi_world();
  if (!w) return;
  w.reset();
  MPI_Finalize();
#endif
}

const char* mpi_build_info() {
#ifdef HOSMO_WITH_MPI
  static std::string info = [] {
    char v[MPI_MAX_LIBRARY_VERSION_STRING];
    int n = 0;
    MPI_Get_library_version(v, &n);
    std::string s(v, static_cast<std::size_t>(n));
    const std::size_t cut = s.find_first_of(",\n");
    return "with MPI (" + s.substr(0, cut) + ")";
  }();
  return info.c_str();
#else
  return "without MPI";
#endif
}

}  // namespace hosmo::cli
