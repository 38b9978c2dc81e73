#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rampmerge::dist {

// The processes of one job: the MPI ranks of `mpirun -n N rampmerge ...` (or `srun`), else this
// process alone, a single rank that never touches MPI. Every collective below must be called by
// every rank in the same order; with one rank each is a copy. MPI is initialised once per
// process, so make one Ranks, in main(), and pass it down. Not copyable.
//
// A rank that dies makes mpirun stop the others (they are blocked in a collective, or see it at
// the next one); its message names the rank. Collectives that fail end the job with MPI_Abort.
class Ranks {
 public:
  // Joins the MPI job when this process was started as one of its ranks (mpirun, mpiexec or
  // srun set OMPI_COMM_WORLD_SIZE / PMIX_RANK / PMI_RANK), else one rank without MPI.
  // Throws: Error if MPI cannot be initialised.
  Ranks();
  ~Ranks();
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  // True when this process is one rank of an MPI job (even of size 1).
  bool mpi() const { return mpi_; }
  // "rank 2 of 3", for messages.
  std::string describe() const;

  // Every rank's bytes, in rank order, on rank 0; an empty vector elsewhere.
  std::vector<std::string> gather(std::string_view mine) const;
  // Every rank's bytes, in rank order, on every rank.
  std::vector<std::string> all_gather(std::string_view mine) const;
  // Rank 0's bytes on every rank (`mine` is ignored elsewhere).
  std::string broadcast(std::string_view mine) const;
  // Rank 0 hands each rank its element of `parts` (size() of them, ignored elsewhere).
  std::string scatter(const std::vector<std::string>& parts) const;
  // The sum over ranks of one integer, on every rank.
  int64_t sum(int64_t mine) const;
  void barrier() const;
  // Ends every rank of the job with `code`; a single rank exits.
  [[noreturn]] void abort(int code) const;

  // Whether an environment (this process's) marks it as an MPI rank: for child processes, which
  // must not be (they are started without those variables).
  static bool launched_by_mpi();
  // The names of the variables an MPI launcher sets (OMPI_*, PMIX_*, PMI_*), which a child
  // process that is not a rank must not inherit.
  static bool is_launcher_variable(std::string_view name);

 private:
  bool mpi_ = false;
  int rank_ = 0;
  int size_ = 1;
};

}  // namespace rampmerge::dist
