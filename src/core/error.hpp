#pragma once

#include <stdexcept>
#include <string>

namespace rampmerge {

// Base of every error the project throws for a run-time failure. Caught only in main().
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A bad config file: unknown key, wrong type, out-of-range value. The message names file, key,
// value.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// A network or geometry folder that is missing or does not fit (lanes, goal line, lengths).
class NetworkError : public Error {
 public:
  using Error::Error;
};

// A failure inside SUMO, or a command the bridge refused before it reached SUMO.
// The message carries the call, the vehicle and the simulation time.
class SumoError : public Error {
 public:
  using Error::Error;
};

// A checkpoint that cannot be written or read: truncated, corrupted, wrong version or shape.
class CheckpointError : public Error {
 public:
  using Error::Error;
};

// A capture file that cannot be read or does not match its network.
class CaptureError : public Error {
 public:
  using Error::Error;
};

// Any other input/output failure; the message names the file.
class IoError : public Error {
 public:
  using Error::Error;
};

}  // namespace rampmerge
