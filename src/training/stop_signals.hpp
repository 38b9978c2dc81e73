#pragma once

namespace rampmerge::training {

// SIGINT and SIGTERM handlers for the lifetime of the object (the previous ones come back
// after): a training loop polls raised() between episodes, writes a checkpoint and stops.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  bool raised() const;

 private:
  void (*int_)(int);
  void (*term_)(int);
};

}  // namespace rampmerge::training
