#include "python/vector_sync.hpp"

#include <linux/futex.h>
#include <poll.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <climits>
#include <cstring>
#include <ctime>
#include <tuple>
#include <utility>

#include "python/env_core.hpp"

namespace rampmerge::python {
namespace {

constexpr int kSliceMs = 20;  // how long a sleeper sleeps before it looks at the sockets again

// The shared block's address and size. Throws: ValueError unless it is 64-byte aligned.
std::pair<unsigned char*, size_t> block_memory(const py::buffer& block) {
  const py::buffer_info b = block.request(true);
  if (reinterpret_cast<uintptr_t>(b.ptr) % SyncSlot::kSize != 0) {
    throw py::value_error("vector sync: the shared block is not 64-byte aligned");
  }
  return {static_cast<unsigned char*>(b.ptr), size_t(b.size) * size_t(b.itemsize)};
}

// Slot `index` of a block of `bytes` at `base`. Throws: ValueError for a slot outside it.
unsigned char* slot_in(unsigned char* base, size_t bytes, int index) {
  if (index < 0 || (size_t(index) + 1) * SyncSlot::kSize > bytes) {
    throw py::value_error("vector sync: slot " + std::to_string(index) +
                          " lies outside the shared block of " + std::to_string(bytes) + " bytes");
  }
  return base + size_t(index) * SyncSlot::kSize;
}

unsigned char* slot_of(const py::buffer& block, int index) {
  const auto [base, bytes] = block_memory(block);
  return slot_in(base, bytes, index);
}

std::atomic_ref<uint32_t> word(unsigned char* slot, size_t offset) {
  return std::atomic_ref<uint32_t>(*reinterpret_cast<uint32_t*>(slot + offset));
}

void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Sleeps while *w == expected, for at most one slice. The futex is not private: the word lives in
// memory shared between processes.
void futex_sleep(unsigned char* slot, size_t offset, uint32_t expected) {
  timespec ts{0, long(kSliceMs) * 1000000L};
  syscall(SYS_futex, reinterpret_cast<uint32_t*>(slot + offset), FUTEX_WAIT, expected, &ts, nullptr,
          0);
}

void futex_wake(unsigned char* slot, size_t offset) {
  syscall(SYS_futex, reinterpret_cast<uint32_t*>(slot + offset), FUTEX_WAKE, INT_MAX, nullptr,
          nullptr, 0);
}

// Bumps the counter at `offset` and wakes its sleepers, if any. Sequentially consistent on both
// sides, so that a sleeper that registered before the bump is woken and one that registered after
// it sees the new value before it sleeps.
void bump(unsigned char* slot, size_t offset, size_t waiters) {
  word(slot, offset).fetch_add(1);
  if (word(slot, waiters).load() != 0) futex_wake(slot, offset);
}

// Waits until ready(): spins for up to spin_us, then sleeps on the counter at `offset` in slices,
// calling between_slices() after each; it returns false to give up (then so does this).
template <class Ready, class Slice>
bool wait_until(unsigned char* slot, size_t offset, size_t waiters, int spin_us, Ready ready,
                Slice between_slices) {
  if (ready()) return true;
  if (spin_us > 0) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::microseconds(spin_us);
    for (unsigned i = 1;; ++i) {
      cpu_relax();
      if (ready()) return true;
      if (i % 64 == 0 && std::chrono::steady_clock::now() > end) break;
    }
  }
  for (;;) {
    const uint32_t seen = word(slot, offset).load();
    word(slot, waiters).fetch_add(1);
    if (!ready()) futex_sleep(slot, offset, seen);
    word(slot, waiters).fetch_sub(1);
    if (ready()) return true;
    if (!between_slices()) return false;
  }
}

bool peer_closed(int fd) {
  pollfd p{fd, POLLRDHUP, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLRDHUP | POLLERR | POLLNVAL)) != 0;
}

}  // namespace

SyncParent::SyncParent(const py::object& block, const std::vector<int>& indices,
                       const std::vector<int>& fds, int spin_us)
    : block_(block), indices_(indices), fds_(fds), spin_us_(spin_us) {
  if (fds.size() != indices.size()) throw py::value_error("vector sync: one socket per worker");
  std::tie(base_, bytes_) = block_memory(py::reinterpret_borrow<py::buffer>(block));
  for (int i : indices_) slot(i);
}

unsigned char* SyncParent::slot(int index) const {
  if (base_ == nullptr) throw std::runtime_error("vector sync: the shared block was released");
  return slot_in(base_, bytes_, index);
}

void SyncParent::post(int index, int cmd) {
  unsigned char* s = slot(index);
  s[SyncSlot::kCmd] = static_cast<unsigned char>(cmd);
  bump(s, SyncSlot::kGo, SyncSlot::kGoWaiters);
}

void SyncParent::post_steps() {
  for (int i : indices_) post(i, kStepCmd);
}

int SyncParent::wait() {
  for (int i : indices_) slot(i);
  int dead = -1;
  py::gil_scoped_release nogil;
  for (size_t k = 0; k < indices_.size() && dead < 0; ++k) {
    unsigned char* s = base_ + size_t(indices_[k]) * SyncSlot::kSize;
    const auto answered = [s] {
      return word(s, SyncSlot::kDone).load() == word(s, SyncSlot::kGo).load();
    };
    const auto between = [&] {
      if (peer_closed(fds_[k])) {
        dead = int(k);
        return false;
      }
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      return true;
    };
    wait_until(s, SyncSlot::kDone, SyncSlot::kDoneWaiters, spin_us_, answered, between);
  }
  return dead;
}

int SyncParent::status(int index) const { return slot(index)[SyncSlot::kStatus]; }

bool SyncParent::all_plain() const {
  for (int i : indices_) {
    if (slot(i)[SyncSlot::kStatus] != kStepDone) return false;
  }
  return true;
}

void SyncParent::release() {
  base_ = nullptr;
  bytes_ = 0;
  block_ = py::none();
}

namespace {
void finish(unsigned char* s, int status) {
  s[SyncSlot::kStatus] = static_cast<unsigned char>(status);
  bump(s, SyncSlot::kDone, SyncSlot::kDoneWaiters);
}
}  // namespace

void sync_finish(const py::buffer& block, int index, int status) {
  finish(slot_of(block, index), status);
}

std::string sync_serve(Core& core, const py::buffer& block, int index, const py::buffer& row,
                       int fd, int spin_us) {
  unsigned char* s = slot_of(block, index);
  for (;;) {
    const uint32_t seen = word(s, SyncSlot::kSeen).load();
    const auto posted = [s, seen] { return word(s, SyncSlot::kGo).load() != seen; };
    bool go = false;
    {
      py::gil_scoped_release nogil;
      go = wait_until(s, SyncSlot::kGo, SyncSlot::kGoWaiters, spin_us, posted,
                      [fd] { return !peer_closed(fd); });
    }
    if (!go) return "closed";
    word(s, SyncSlot::kSeen).store(seen + 1);  // the parent posts once, then waits for the answer
    if (s[SyncSlot::kCmd] == kCallCmd) {
      finish(s, kCallAck);
      return "call";
    }
    finish(s, core.step_ego_into(row, true) ? kStepFinal : kStepDone);
  }
}

}  // namespace rampmerge::python
