#include "training/parallel_loop.hpp"

#include <spdlog/spdlog.h>

#include <cstring>
#include <limits>

#include "core/error.hpp"
#include "training/stop_signals.hpp"

namespace rampmerge::training {

namespace {

constexpr uint32_t kParallelFormat = 1;

// What the ranks share in one section of the checkpoint.
struct Shared {
  int32_t ranks = 1;
  int32_t round_steps = 0;
  int64_t episodes = 0;  // over all ranks
  int64_t steps = 0;     // env steps over all ranks
  int64_t rounds = 0;
  int64_t merge_owed = 0;  // the learner's updates for the last round's transitions, not made yet
  int64_t traffic_owed = 0;
};

std::string encode(const Shared& s) {
  agent::BinaryWriter w;
  w.write_u32(kParallelFormat);
  w.write_i32(s.ranks);
  w.write_i32(s.round_steps);
  for (int64_t v : {s.episodes, s.steps, s.rounds, s.merge_owed, s.traffic_owed}) w.write_i64(v);
  return std::move(w).take();
}

Shared decode(agent::BinaryReader r) {
  if (r.read_u32("parallel-training section format") != kParallelFormat)
    r.fail("unknown parallel-training section format");
  Shared s;
  s.ranks = r.read_i32("ranks");
  s.round_steps = r.read_i32("round steps");
  s.episodes = r.read_i64("episodes");
  s.steps = r.read_i64("steps");
  s.rounds = r.read_i64("rounds");
  s.merge_owed = r.read_i64("merge updates owed");
  s.traffic_owed = r.read_i64("traffic updates owed");
  r.expect_end();
  return s;
}

// One rank's report of a round: a collector's episodes and transitions; everyone's stop flag.
struct Report {
  bool stop = false;
  std::vector<EpisodeRecord> records;
  std::string transitions;  // encoded by a collector's sink, in the order they were made
};

void write_record(agent::BinaryWriter& w, const EpisodeRecord& r) {
  w.write_i64(r.episode);
  w.write_i64(r.global_step);
  w.write_i32(r.steps);
  w.write_u32(static_cast<uint32_t>(r.outcome));
  for (double v : {r.ego_return, r.front_return, r.traffic_return, r.sigma, r.traffic_sigma,
                   r.critic_loss, r.actor_loss, r.traffic_critic_loss, r.traffic_actor_loss,
                   r.ramp_length_m, r.differential_m, r.gap_m}) {
    w.write_f64(v);
  }
  w.write_i32(r.merge_updates);
  w.write_i32(r.traffic_updates);
  w.write_i32(r.reactive_vehicles);
}

EpisodeRecord read_record(agent::BinaryReader& rd) {
  EpisodeRecord r;
  r.episode = rd.read_i64("episode");
  r.global_step = rd.read_i64("global step");
  r.steps = rd.read_i32("steps");
  r.outcome = static_cast<reward::Outcome>(rd.read_u32("outcome"));
  for (double* v : {&r.ego_return, &r.front_return, &r.traffic_return, &r.sigma, &r.traffic_sigma,
                    &r.critic_loss, &r.actor_loss, &r.traffic_critic_loss, &r.traffic_actor_loss,
                    &r.ramp_length_m, &r.differential_m, &r.gap_m}) {
    *v = rd.read_f64("record value");
  }
  r.merge_updates = rd.read_i32("merge updates");
  r.traffic_updates = rd.read_i32("traffic updates");
  r.reactive_vehicles = rd.read_i32("reactive vehicles");
  return r;
}

std::string encode(const Report& rep) {
  agent::BinaryWriter w;
  w.write_bool(rep.stop);
  w.write_u64(rep.records.size());
  for (const auto& r : rep.records) write_record(w, r);
  w.write_string(rep.transitions);
  return std::move(w).take();
}

Report decode_report(const std::string& bytes, int rank) {
  agent::BinaryReader rd(bytes, "round report of rank " + std::to_string(rank));
  Report rep;
  rep.stop = rd.read_bool("stop");
  const uint64_t n = rd.read_u64("records");
  for (uint64_t i = 0; i < n; ++i) rep.records.push_back(read_record(rd));
  rep.transitions = rd.read_string("transitions");
  rd.expect_end();
  return rep;
}

// A collector's transitions, as bytes: merge flag, state, action, return, next state, done, steps.
void write_transition(std::string& out, bool merge, std::span<const float> s, double a, double r,
                      std::span<const float> s1, bool done, int steps) {
  auto put = [&out](const void* p, size_t n) { out.append(static_cast<const char*>(p), n); };
  const uint8_t head[4] = {uint8_t(merge), uint8_t(done), uint8_t(steps), uint8_t(s.size())};
  put(head, 4);
  put(&a, 8);
  put(&r, 8);
  put(s.data(), s.size() * sizeof(float));
  put(s1.data(), s1.size() * sizeof(float));
}

// Stores every transition of `bytes` in the learner's replays, in order; the updates they owe.
void insert_transitions(Trainer& learner, const std::string& bytes, int rank, int64_t& merge_owed,
                        int64_t& traffic_owed) {
  std::vector<float> s, s1;
  size_t at = 0;
  while (at < bytes.size()) {
    if (bytes.size() - at < 20)
      throw Error("transitions of rank " + std::to_string(rank) + ": cut short");
    const auto* head = reinterpret_cast<const uint8_t*>(bytes.data() + at);
    const bool merge = head[0] != 0, done = head[1] != 0;
    const int steps = head[2], dim = head[3];
    double a = 0, r = 0;
    std::memcpy(&a, bytes.data() + at + 4, 8);
    std::memcpy(&r, bytes.data() + at + 12, 8);
    at += 20;
    const size_t n = size_t(dim) * sizeof(float);
    if (bytes.size() - at < 2 * n)
      throw Error("transitions of rank " + std::to_string(rank) + ": cut short");
    s.resize(size_t(dim));
    s1.resize(size_t(dim));
    std::memcpy(s.data(), bytes.data() + at, n);
    std::memcpy(s1.data(), bytes.data() + at + n, n);
    at += 2 * n;
    if (learner.remember(merge, s, a, r, s1, done, steps)) ++(merge ? merge_owed : traffic_owed);
  }
}

std::string rank_section(int r) { return "rank" + std::to_string(r); }

// Every rank learns whether rank 0 succeeded at something only it does, and why not.
void agree(const dist::Ranks& ranks, const std::string& error_on_root) {
  const std::string e = ranks.broadcast(error_on_root);
  if (!e.empty()) throw CheckpointError(e);
}

// Resumes every rank from rank 0's latest checkpoint; returns the shared state.
Shared resume(Trainer& trainer, RunFolder* run, const dist::Ranks& ranks, int round_steps) {
  std::string error;
  std::vector<std::string> parts;
  Shared shared;
  bool found = false;
  if (ranks.root()) {
    try {
      std::string warn;
      const auto ckpt = run->latest_checkpoint(&warn);
      if (!warn.empty()) spdlog::warn("skipped unreadable checkpoints: {}", warn);
      if (ckpt) {
        const auto file = agent::CheckpointFile::read(*ckpt);
        if (!file.has_section(kParallelSection)) {
          throw CheckpointError(file.source() +
                                ": written by a single-process run; resume it without mpirun");
        }
        shared = decode(file.section(kParallelSection));
        if (shared.ranks != ranks.size()) {
          throw CheckpointError(file.source() + ": written by " + std::to_string(shared.ranks) +
                                " ranks; resume with mpirun -n " + std::to_string(shared.ranks));
        }
        if (shared.round_steps != round_steps) {
          throw CheckpointError(file.source() + ": written with --round-steps " +
                                std::to_string(shared.round_steps) + ", not " +
                                std::to_string(round_steps));
        }
        parts.push_back(file.serialize());
        for (int r = 1; r < ranks.size(); ++r) {
          auto rd = file.section(rank_section(r));
          parts.push_back(rd.read_string("rank checkpoint"));
        }
        found = true;
        spdlog::info("resuming '{}' from {} after episode {} ({} ranks)", run->dir().string(),
                     ckpt->filename().string(), shared.episodes, ranks.size());
      } else {
        spdlog::info("resuming '{}': no checkpoint yet, starting from episode 0",
                     run->dir().string());
        parts.assign(size_t(ranks.size()), std::string());
      }
    } catch (const Error& e) {
      error = e.what();
      parts.assign(size_t(ranks.size()), std::string());
    }
  }
  agree(ranks, error);
  const std::string mine = ranks.scatter(parts);
  if (!mine.empty()) {
    trainer.load(agent::CheckpointFile::parse(mine, "checkpoint of " + ranks.describe()));
  }
  shared = decode(agent::BinaryReader(ranks.broadcast(found ? encode(shared) : encode(Shared{})),
                                      "parallel-training state"));
  if (ranks.root()) run->truncate_metrics(shared.episodes);
  return shared;
}

void checkpoint(const Trainer& trainer, RunFolder* run, const dist::Ranks& ranks,
                const Shared& shared, bool periodic) {
  std::string mine;  // a collector's whole checkpoint; the learner's sections go in the file itself
  if (!ranks.root()) {
    agent::CheckpointFile file;
    trainer.save(file);
    mine = file.serialize();
  }
  const auto all = ranks.gather(mine);
  if (!ranks.root()) return;
  agent::CheckpointFile file;
  trainer.save(file);
  file.add_section(std::string(kParallelSection), encode(shared));
  for (int r = 1; r < ranks.size(); ++r) {
    agent::BinaryWriter w;
    w.write_string(all[size_t(r)]);
    file.add_section(rank_section(r), std::move(w));
  }
  run->write_checkpoint(file.serialize(), shared.episodes, periodic);
}

}  // namespace

LoopEnd train_parallel(Trainer& trainer, RunFolder* run, const config::Config& config,
                       const dist::Ranks& ranks, const ParallelOptions& options,
                       const LoopHooks& hooks) {
  if (options.round_steps < 1) throw ConfigError("train --round-steps: must be at least 1");
  if (ranks.size() < 2) throw ConfigError("train: parallel training needs at least 2 ranks");
  const int n = ranks.size();
  const bool learner = ranks.root();
  trainer.set_rank_stream(ranks.rank());
  std::string transitions;
  if (!learner) {
    trainer.set_transition_sink([&transitions](bool merge, std::span<const float> s, double a,
                                               double r, std::span<const float> s1, bool done,
                                               int steps) {
      write_transition(transitions, merge, s, a, r, s1, done, steps);
    });
  }
  Shared shared;
  shared.ranks = n;
  shared.round_steps = options.round_steps;
  if (options.resume) shared = resume(trainer, run, ranks, options.round_steps);
  trainer.set_episodes_total(std::numeric_limits<int64_t>::max());
  const int64_t total = config.train.episodes;
  const int64_t every = config.train.checkpoint_every;
  const StopSignals stop;
  // the collectors act with the learner's actors
  trainer.set_actor_parameters(ranks.broadcast(learner ? trainer.actor_parameters() : ""));
  while (shared.episodes < total) {
    // the round: collectors step their environments while the learner makes the updates the
    // previous round's transitions owe
    Report mine;
    if (learner) {
      trainer.learn(shared.merge_owed, shared.traffic_owed);
      shared.merge_owed = shared.traffic_owed = 0;
    } else {
      transitions.clear();
      int64_t steps = 0;
      while (steps < options.round_steps || trainer.in_episode()) {
        trainer.step();
        ++steps;
        if (trainer.episode_finished()) mine.records.push_back(trainer.last_episode());
      }
      mine.transitions = std::move(transitions);
    }
    mine.stop = stop.raised();
    const auto all = ranks.gather(encode(mine));

    // the learner stores the round's transitions and episodes in rank order
    std::string state;
    if (learner) {
      bool stop_now = false;
      const int64_t before = shared.episodes;
      for (int r = 0; r < n; ++r) {
        Report rep = decode_report(all[size_t(r)], r);
        stop_now |= rep.stop;
        insert_transitions(trainer, rep.transitions, r, shared.merge_owed, shared.traffic_owed);
        for (auto& e : rep.records) {
          shared.steps += e.steps;
          e.episode = ++shared.episodes;
          e.global_step = shared.steps;
          run->append_metrics(e);
          if (hooks.on_episode) hooks.on_episode(e);
        }
      }
      ++shared.rounds;
      const bool finished = shared.episodes >= total;
      if (finished) {  // the last round's updates, before the last checkpoint
        trainer.learn(shared.merge_owed, shared.traffic_owed);
        shared.merge_owed = shared.traffic_owed = 0;
      }
      const bool periodic = shared.episodes / every != before / every || finished;
      agent::BinaryWriter w;
      w.write_string(encode(shared));
      w.write_bool(periodic);
      w.write_bool(stop_now);
      w.write_string(trainer.actor_parameters());
      state = std::move(w).take();
    }
    // everyone learns the round's outcome and the learner's actors
    const std::string got = ranks.broadcast(state);
    agent::BinaryReader rd(got, "round state");
    shared = decode(agent::BinaryReader(rd.read_string("shared"), "parallel-training state"));
    const bool periodic = rd.read_bool("periodic");
    const bool stop_now = rd.read_bool("stop");
    const std::string actors = rd.read_string("actors");
    if (!learner) trainer.set_actor_parameters(actors);
    if (periodic || stop_now) {
      checkpoint(trainer, run, ranks, shared, periodic);
      if (periodic && learner && hooks.on_checkpoint)
        hooks.on_checkpoint(run->checkpoint_file(shared.episodes));
    }
    if (stop_now && shared.episodes < total) {
      if (learner) {
        spdlog::info("interrupted after episode {}: checkpoint written; continue with --resume",
                     shared.episodes);
      }
      return LoopEnd::kInterrupted;
    }
  }
  return LoopEnd::kDone;
}

}  // namespace rampmerge::training
