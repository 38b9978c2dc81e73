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
// has a core) and then sleep on it with a futex. The socket stays for calls, the pickled extras of
// an ended episode, errors, and to see the other side die.
struct SyncSlot {
  static constexpr size_t kSize = 64;
  static constexpr size_t kGo = 0, kDone = 4, kGoWaiters = 8, kDoneWaiters = 12, kSeen = 16,
                          kCmd = 20, kStatus = 21;
};

// What a go asks (SyncSlot::kCmd) and how a worker answered it (SyncSlot::kStatus).
enum SyncCmd : uint8_t { kStepCmd = 0, kCallCmd = 1 };
enum SyncStatus : uint8_t { kStepDone = 0, kStepFinal = 1, kStepError = 2, kCallAck = 3 };

// The parent: starts worker `index`'s step (or call) by bumping its go.
void sync_post(const py::buffer& block, int index, int cmd);

// The parent: waits until every worker in `indices` answered its last go (done == go). Polls
// their sockets `fds` every 20 ms while asleep and checks for Python signals (a KeyboardInterrupt
// is raised from here). Returns -1, or the position in `indices` of a worker whose socket closed
// (it died) before answering.
int sync_wait(const py::buffer& block, const std::vector<int>& indices, const std::vector<int>& fds,
              int spin_us);

// A worker: marks its go answered with `status` (after the pickled extras or error it sent).
void sync_finish(const py::buffer& block, int index, int status);

// A worker's step loop: waits for go, steps `core` on its row (Core::step_ego_into) and answers,
// until a go asks for a call ("call": acked, the call is on the socket), a step ends the episode
// ("ended": the row holds the last step; the caller resets, sends the extras and finishes with
// kStepFinal), or the parent's socket `fd` closed ("closed"). A step's exception propagates; the
// caller then sends it and finishes with kStepError.
std::string sync_serve(Core& core, const py::buffer& block, int index, const py::buffer& row,
                       int fd, int spin_us);

}  // namespace rampmerge::python
