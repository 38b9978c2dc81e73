#include "dist/ranks.hpp"

#include <mpi.h>

#include <cstdlib>
#include <cstring>

#include "core/error.hpp"

namespace rampmerge::dist {

namespace {

void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, text, &len);
  // a failed collective leaves the job unusable: every rank must stop
  std::fprintf(stderr, "rampmerge: MPI %s failed: %.*s\n", what, len, text);
  MPI_Abort(MPI_COMM_WORLD, 1);
  std::abort();
}

// Where each rank's bytes start in the concatenation of all; returns the total. Throws: Error
// beyond what one MPI call can move.
int64_t offsets_of(const std::vector<int>& lengths, std::vector<int>& offsets) {
  offsets.assign(lengths.size(), 0);
  int64_t total = 0;
  for (size_t r = 0; r < lengths.size(); ++r) {
    offsets[r] = static_cast<int>(total);
    total += lengths[r];
  }
  if (total >= int64_t(1) << 31) throw Error("MPI: 2 GiB or more to gather in one call");
  return total;
}

// One rank's byte count, as MPI counts them. Throws: Error from 2 GiB on.
int count_of(std::string_view bytes) {
  if (bytes.size() >= size_t(1) << 31) throw Error("MPI: 2 GiB or more from one rank in one call");
  return static_cast<int>(bytes.size());
}

// The gathered bytes cut back into one string per rank, in rank order.
std::vector<std::string> split(const std::string& all, const std::vector<int>& offsets,
                               const std::vector<int>& lengths) {
  std::vector<std::string> out;
  out.reserve(lengths.size());
  for (size_t r = 0; r < lengths.size(); ++r)
    out.emplace_back(all.substr(size_t(offsets[r]), size_t(lengths[r])));
  return out;
}

// Every rank's bytes, in rank order, on rank 0 (an empty vector elsewhere).
std::vector<std::string> gather_bytes(std::string_view mine, int size, int rank) {
  const int n = count_of(mine);
  std::vector<int> lengths(size_t(size), 0);
  check(MPI_Gather(&n, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "gather");
  std::vector<int> offsets;
  const int64_t total = offsets_of(lengths, offsets);
  std::string all(rank == 0 ? size_t(total) : 0, '\0');
  check(MPI_Gatherv(mine.data(), n, MPI_BYTE, all.data(), lengths.data(), offsets.data(), MPI_BYTE,
                    0, MPI_COMM_WORLD),
        "gatherv");
  if (rank != 0) return {};
  return split(all, offsets, lengths);
}

// Every rank's bytes, in rank order, on every rank.
std::vector<std::string> all_gather_bytes(std::string_view mine, int size) {
  const int n = count_of(mine);
  std::vector<int> lengths(size_t(size), 0);
  check(MPI_Allgather(&n, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD), "allgather");
  std::vector<int> offsets;
  const int64_t total = offsets_of(lengths, offsets);
  std::string all(size_t(total), '\0');
  check(MPI_Allgatherv(mine.data(), n, MPI_BYTE, all.data(), lengths.data(), offsets.data(),
                       MPI_BYTE, MPI_COMM_WORLD),
        "allgatherv");
  return split(all, offsets, lengths);
}

}  // namespace

bool Ranks::is_launcher_variable(std::string_view name) {
  for (std::string_view p : {"OMPI_", "PMIX_", "PMI_", "OPAL_", "HYDRA_", "MPI_LOCALRANKID"}) {
    if (name.substr(0, p.size()) == p) return true;
  }
  return false;
}

bool Ranks::launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(v) != nullptr) return true;
  }
  return false;
}

Ranks::Ranks() {
  if (!launched_by_mpi()) return;
  int flag = 0;
  MPI_Initialized(&flag);
  if (!flag && MPI_Init(nullptr, nullptr) != MPI_SUCCESS)
    throw Error("cannot initialise MPI (started by mpirun?)");
  // errors come back to check(), which says what failed before it aborts the job
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  mpi_ = true;
}

Ranks::~Ranks() {
  if (!mpi_) return;
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

std::string Ranks::describe() const {
  return "rank " + std::to_string(rank_) + " of " + std::to_string(size_);
}

std::vector<std::string> Ranks::gather(std::string_view mine) const {
  if (!mpi_) return {std::string(mine)};
  return gather_bytes(mine, size_, rank_);
}

std::vector<std::string> Ranks::all_gather(std::string_view mine) const {
  if (!mpi_) return {std::string(mine)};
  return all_gather_bytes(mine, size_);
}

std::string Ranks::broadcast(std::string_view mine) const {
  if (!mpi_) return std::string(mine);
  int64_t n = rank_ == 0 ? int64_t(mine.size()) : 0;
  check(MPI_Bcast(&n, 1, MPI_INT64_T, 0, MPI_COMM_WORLD), "broadcast");
  if (n > int64_t(1) << 31) throw Error("MPI: more than 2 GiB to broadcast in one call");
  std::string out = rank_ == 0 ? std::string(mine) : std::string(size_t(n), '\0');
  check(MPI_Bcast(out.data(), static_cast<int>(n), MPI_BYTE, 0, MPI_COMM_WORLD), "broadcast");
  return out;
}

std::string Ranks::scatter(const std::vector<std::string>& parts) const {
  if (!mpi_) return parts.empty() ? std::string() : parts[0];
  if (rank_ == 0 && int(parts.size()) != size_) throw Error("MPI scatter: one part per rank");
  // small and rare (resume): rank 0 sends each rank its part
  if (rank_ == 0) {
    for (int r = 1; r < size_; ++r) {
      const int64_t n = int64_t(parts[size_t(r)].size());
      check(MPI_Send(&n, 1, MPI_INT64_T, r, 1, MPI_COMM_WORLD), "send");
      check(MPI_Send(parts[size_t(r)].data(), static_cast<int>(n), MPI_BYTE, r, 2, MPI_COMM_WORLD),
            "send");
    }
    return parts[0];
  }
  int64_t n = 0;
  check(MPI_Recv(&n, 1, MPI_INT64_T, 0, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "receive");
  std::string out(size_t(n), '\0');
  check(
      MPI_Recv(out.data(), static_cast<int>(n), MPI_BYTE, 0, 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
      "receive");
  return out;
}

int64_t Ranks::sum(int64_t mine) const {
  if (!mpi_) return mine;
  int64_t s = 0;  // integers: exact in any order
  check(MPI_Allreduce(&mine, &s, 1, MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD), "allreduce");
  return s;
}

void Ranks::barrier() const {
  if (mpi_) check(MPI_Barrier(MPI_COMM_WORLD), "barrier");
}

void Ranks::abort(int code) const {
  std::fflush(stdout);
  std::fflush(stderr);
  if (mpi_ && size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

}  // namespace rampmerge::dist
