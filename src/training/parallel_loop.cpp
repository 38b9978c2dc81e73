#include "training/parallel_loop.hpp"

#include <spdlog/spdlog.h>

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
  int64_t merge_carry = 0;  // vehicle-steps whose update is not made yet (fewer than N)
  int64_t traffic_carry = 0;
};

std::string encode(const Shared& s) {
  agent::BinaryWriter w;
  w.write_u32(kParallelFormat);
  w.write_i32(s.ranks);
  w.write_i32(s.round_steps);
  for (int64_t v : {s.episodes, s.steps, s.rounds, s.merge_carry, s.traffic_carry}) w.write_i64(v);
  return std::move(w).take();
}

Shared decode(agent::BinaryReader r) {
  if (r.read_u32("data-parallel section format") != kParallelFormat)
    r.fail("unknown data-parallel section format");
  Shared s;
  s.ranks = r.read_i32("ranks");
  s.round_steps = r.read_i32("round steps");
  s.episodes = r.read_i64("episodes");
  s.steps = r.read_i64("steps");
  s.rounds = r.read_i64("rounds");
  s.merge_carry = r.read_i64("merge carry");
  s.traffic_carry = r.read_i64("traffic carry");
  r.expect_end();
  return s;
}

// One rank's report of a round.
struct Report {
  Trainer::Owed owed;
  int64_t steps = 0;
  bool merge_ready = false;  // its replay holds a batch
  bool traffic_ready = false;
  bool stop = false;
  std::vector<EpisodeRecord> records;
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
  w.write_i64(rep.owed.merge);
  w.write_i64(rep.owed.traffic);
  w.write_i64(rep.steps);
  w.write_bool(rep.merge_ready);
  w.write_bool(rep.traffic_ready);
  w.write_bool(rep.stop);
  w.write_u64(rep.records.size());
  for (const auto& r : rep.records) write_record(w, r);
  return std::move(w).take();
}

Report decode_report(const std::string& bytes, int rank) {
  agent::BinaryReader rd(bytes, "round report of rank " + std::to_string(rank));
  Report rep;
  rep.owed.merge = rd.read_i64("merge updates owed");
  rep.owed.traffic = rd.read_i64("traffic updates owed");
  rep.steps = rd.read_i64("steps");
  rep.merge_ready = rd.read_bool("merge ready");
  rep.traffic_ready = rd.read_bool("traffic ready");
  rep.stop = rd.read_bool("stop");
  const uint64_t n = rd.read_u64("records");
  for (uint64_t i = 0; i < n; ++i) rep.records.push_back(read_record(rd));
  rd.expect_end();
  return rep;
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
        if (!file.has_section("data_parallel")) {
          throw CheckpointError(file.source() +
                                ": written by a single-process run; resume it without mpirun");
        }
        shared = decode(file.section("data_parallel"));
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
                                      "data-parallel state"));
  if (ranks.root()) run->truncate_metrics(shared.episodes);
  return shared;
}

void checkpoint(const Trainer& trainer, RunFolder* run, const dist::Ranks& ranks,
                const Shared& shared, bool periodic) {
  agent::CheckpointFile mine;
  trainer.save(mine);
  const auto all = ranks.gather(ranks.root() ? std::string() : mine.serialize());
  if (!ranks.root()) return;
  agent::CheckpointFile file;
  trainer.save(file);
  file.add_section("data_parallel", encode(shared));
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
  const int n = ranks.size();
  trainer.set_rank_stream(ranks.rank());
  trainer.set_deferred_updates(true);
  trainer.set_gradient_hook([&ranks](std::span<float> g) { ranks.mean_in_rank_order(g); });
  Shared shared;
  shared.ranks = n;
  shared.round_steps = options.round_steps;
  if (options.resume) shared = resume(trainer, run, ranks, options.round_steps);
  trainer.set_episodes_total(std::numeric_limits<int64_t>::max());
  const int64_t total = config.train.episodes;
  const int64_t every = config.train.checkpoint_every;
  const StopSignals stop;
  while (shared.episodes < total) {
    // this rank's share of the round, with the networks of the round's start
    Report mine;
    while (mine.steps < options.round_steps || trainer.in_episode()) {
      trainer.step();
      ++mine.steps;
      if (trainer.episode_finished()) mine.records.push_back(trainer.last_episode());
    }
    mine.owed = trainer.take_owed_updates();
    const int batch = config.learner.batch_size;
    mine.merge_ready = trainer.replay_size(true) >= batch;
    mine.traffic_ready = trainer.replay_size(false) >= batch;
    mine.stop = stop.raised();
    const auto all = ranks.allgather(encode(mine));

    // the round's updates, the same on every rank
    std::vector<Report> reports;
    for (int r = 0; r < n; ++r) reports.push_back(decode_report(all[size_t(r)], r));
    bool merge_ready = true, traffic_ready = true, stop_now = false;
    int64_t merge_owed = shared.merge_carry, traffic_owed = shared.traffic_carry;
    for (const auto& rep : reports) {
      merge_ready &= rep.merge_ready;
      traffic_ready &= rep.traffic_ready;
      stop_now |= rep.stop;
      merge_owed += rep.owed.merge;
      traffic_owed += rep.owed.traffic;
    }
    // vehicle-steps before every replay holds a batch make no update, as in one process
    if (!merge_ready) merge_owed = 0;
    if (!traffic_ready) traffic_owed = 0;
    trainer.learn(merge_owed / n, traffic_owed / n);
    shared.merge_carry = merge_owed % n;
    shared.traffic_carry = traffic_owed % n;

    // the round's episodes, in rank order
    const int64_t before = shared.episodes;
    for (auto& rep : reports) {
      for (auto& r : rep.records) {
        shared.steps += r.steps;
        r.episode = ++shared.episodes;
        r.global_step = shared.steps;
        if (ranks.root()) {
          run->append_metrics(r);
          if (hooks.on_episode) hooks.on_episode(r);
        }
      }
    }
    ++shared.rounds;
    const bool periodic = shared.episodes / every != before / every || shared.episodes >= total;
    if (periodic || stop_now) {
      checkpoint(trainer, run, ranks, shared, periodic);
      if (periodic && ranks.root() && hooks.on_checkpoint)
        hooks.on_checkpoint(run->checkpoint_file(shared.episodes));
    }
    if (stop_now && shared.episodes < total) {
      if (ranks.root()) {
        spdlog::info("interrupted after episode {}: checkpoint written; continue with --resume",
                     shared.episodes);
      }
      return LoopEnd::kInterrupted;
    }
  }
  return LoopEnd::kDone;
}

}  // namespace rampmerge::training
