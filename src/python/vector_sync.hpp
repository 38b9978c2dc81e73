#pragma once

#include <pybind11/pybind11.h>

#include <cstdint>
#include <string>
#include <vector>

namespace rampmerge::python {

class Core;
namespace py = pybind11;

// The hand-off between a vector environment (rampmerge/_vector.py) and its worker processes.
//
// Each worker has a 64-byte slot at the start of the vector's shared block: the parent bumps
// `go` to start a step (or, with cmd = kCall, to make the worker read a call from its socket);
// the worker bumps `done` once per go, after writing its results. Both sides first spin for up to
// spin_us on the other's counter (so a step's hand-off costs no system call when every process
// has a core) and then sleep on it with a futex. The socket stays for calls, errors, and to see the
// other side die.
struct SyncSlot {
  static constexpr size_t kSize = 64;
  static constexpr size_t kGo = 0, kDone = 4, kGoWaiters = 8, kDoneWaiters = 12, kSeen = 16,
                          kCmd = 20, kStatus = 21;
};

// What a go asks (SyncSlot::kCmd) and how a worker answered it (SyncSlot::kStatus).
enum SyncCmd : uint8_t { kStepCmd = 0, kCallCmd = 1 };
enum SyncStatus : uint8_t { kStepDone = 0, kStepFinal = 1, kStepError = 2, kCallAck = 3 };

// The parent's side of the slots of a vector's shared block: made once per vector environment
// (it holds the block's address, the workers' slots, their sockets and the spin time), so that a
// step's hand-off costs a few cheap calls. It holds a reference to the block object, but that does
// not keep the memory mapped: call release() before the block is unmapped (every method but
// release() then throws).
class SyncParent {
 public:
  // `block`: the shared block (a writable buffer, 64-byte aligned); `indices`: the workers' slots;
  // `fds`: their sockets, one per slot. Throws: ValueError for a slot outside the block.
  SyncParent(const py::object& block, const std::vector<int>& indices, const std::vector<int>& fds,
             int spin_us);

  // Starts worker `index`'s step or call (cmd) by bumping its go.
  void post(int index, int cmd);
  // Starts every worker's step.
  void post_steps();
  // Waits until every worker answered its last go (done == go). Polls their sockets every 20 ms
  // while asleep and checks for Python signals (a KeyboardInterrupt is raised from here). Returns
  // -1, or the position in `indices` of a worker whose socket closed (it died) before answering.
  int wait();
  // How worker `index` answered its last go (SyncStatus).
  int status(int index) const;
  // Whether every worker answered its last step with kStepDone (nothing to read).
  bool all_plain() const;
  // Forgets the block (idempotent).
  void release();

 private:
  unsigned char* slot(int index) const;

  py::object block_;  // the block object, until release()
  unsigned char* base_ = nullptr;
  size_t bytes_ = 0;
  std::vector<int> indices_, fds_;
  int spin_us_ = 0;
};

// A worker: marks its go answered with `status` (after the pickled error it sent).
void sync_finish(const py::buffer& block, int index, int status);

// A worker's step loop: waits for go, steps `core` on its row (Core::step_ego_into, resetting an
// ended episode at once) and answers kStepDone, or kStepFinal when the episode ended (its final
// fields are in the row), until a go asks for a call ("call": acked, the call is on the socket) or
// the parent's socket `fd` closed ("closed"). A step's exception propagates; the caller then sends
// it and finishes with kStepError.
std::string sync_serve(Core& core, const py::buffer& block, int index, const py::buffer& row,
                       int fd, int spin_us);

}  // namespace rampmerge::python
