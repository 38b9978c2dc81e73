#include "training/parallel_loop.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "core/assert.hpp"
#include "core/error.hpp"
#include "training/stop_signals.hpp"

namespace rampmerge::training {

namespace {

// 3: a learner rank per network, every rank collecting, the step cost's counts (1: rank 0 learned
// both networks, ranks 1.. collected; 2: an unreleased form of 3 without the counts)
constexpr uint32_t kParallelFormat = 3;

// The rank that learns a network (n >= 2 ranks).
int learner_of(bool merge) { return merge ? 0 : 1; }
// The rank whose section a checkpoint's own sections hold: each agent's from its learner, the
// rest (trainer, state record) from rank 0.
int owner_of(std::string_view section) {
  return section == "traffic_agent" ? learner_of(false) : 0;
}

// What the ranks share in one section of the checkpoint.
struct Shared {
  int32_t ranks = 1;
  int32_t round_steps = 0;
  int64_t episodes = 0;  // over all ranks
  int64_t steps = 0;     // env steps over all ranks
  int64_t rounds = 0;
  int64_t merge_owed = 0;  // the learners' updates for the last round's transitions, not made yet
  int64_t traffic_owed = 0;
  int64_t round_env_steps = 0;  // over all ranks in the last round, and the vehicles in them
  int64_t round_vehicle_steps = 0;

  // the updates each rank owes
  std::vector<int64_t> owed() const {
    std::vector<int64_t> v(size_t(ranks), 0);
    v[size_t(learner_of(true))] += merge_owed;
    v[size_t(learner_of(false))] += traffic_owed;
    return v;
  }
};

std::string encode(const Shared& s) {
  agent::BinaryWriter w;
  w.write_u32(kParallelFormat);
  w.write_i32(s.ranks);
  w.write_i32(s.round_steps);
  for (int64_t v : {s.episodes, s.steps, s.rounds, s.merge_owed, s.traffic_owed, s.round_env_steps,
                    s.round_vehicle_steps}) {
    w.write_i64(v);
  }
  return std::move(w).take();
}

Shared decode(agent::BinaryReader r) {
  const uint32_t format = r.read_u32("parallel-training section format");
  if (format == 1 || format == 2) {
    r.fail("written by an earlier build's parallel scheme (format " + std::to_string(format) +
           "); resume it with that build, or train afresh");
  }
  if (format != kParallelFormat) r.fail("unknown parallel-training section format");
  Shared s;
  s.ranks = r.read_i32("ranks");
  s.round_steps = r.read_i32("round steps");
  s.episodes = r.read_i64("episodes");
  s.steps = r.read_i64("steps");
  s.rounds = r.read_i64("rounds");
  s.merge_owed = r.read_i64("merge updates owed");
  s.traffic_owed = r.read_i64("traffic updates owed");
  s.round_env_steps = r.read_i64("last round's env steps");
  s.round_vehicle_steps = r.read_i64("last round's vehicle-steps");
  r.expect_end();
  return s;
}

// What an env step costs in updates, as a fraction: a third of an update per vehicle present
// (SUMO's side of a step costs ~2.6 us a vehicle, an update ~8.4 us; docs/training.md), from the
// vehicles of the last round's steps; one update before the first round.
constexpr int64_t kVehicleStepsPerUpdate = 3;
// In thousandths of an update, so that round_shares' products stay small whatever the counts.
StepCost step_cost(const Shared& s) {
  if (s.round_env_steps <= 0 || s.round_vehicle_steps <= 0) return {};
  constexpr int64_t kDen = 1000;
  const int64_t num = (kDen * s.round_vehicle_steps) / (kVehicleStepsPerUpdate * s.round_env_steps);
  return {std::max<int64_t>(1, num), kDen};
}

// One rank's report of a round: its episodes, transitions and stop flag, and the actor it learns.
struct Report {
  bool stop = false;
  std::vector<EpisodeRecord> records;
  std::string transitions;   // encoded by the rank's sink, in the order they were made
  std::string actor;         // a learner's actor parameters (empty on other ranks)
  int64_t merge_decays = 0;  // the round's vehicle-steps of each network (sigma decays)
  int64_t traffic_decays = 0;
  int64_t env_steps = 0;  // the round's env steps, and the vehicles present after each, summed
  int64_t vehicle_steps = 0;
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
  w.write_u32(r.demo ? 1u : 0u);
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
  r.demo = rd.read_u32("demo") != 0;
  return r;
}

std::string encode(const Report& rep) {
  agent::BinaryWriter w;
  w.write_bool(rep.stop);
  w.write_u64(rep.records.size());
  for (const auto& r : rep.records) write_record(w, r);
  w.write_string(rep.transitions);
  w.write_string(rep.actor);
  w.write_i64(rep.merge_decays);
  w.write_i64(rep.traffic_decays);
  w.write_i64(rep.env_steps);
  w.write_i64(rep.vehicle_steps);
  return std::move(w).take();
}

Report decode_report(const std::string& bytes, int rank) {
  agent::BinaryReader rd(bytes, "round report of rank " + std::to_string(rank));
  Report rep;
  rep.stop = rd.read_bool("stop");
  const uint64_t n = rd.read_u64("records");
  for (uint64_t i = 0; i < n; ++i) rep.records.push_back(read_record(rd));
  rep.transitions = rd.read_string("transitions");
  rep.actor = rd.read_string("actor");
  rep.merge_decays = rd.read_i64("merge decays");
  rep.traffic_decays = rd.read_i64("traffic decays");
  rep.env_steps = rd.read_i64("env steps");
  rep.vehicle_steps = rd.read_i64("vehicle-steps");
  rd.expect_end();
  return rep;
}

std::string rank_section(int r) { return "rank" + std::to_string(r); }

// A section of the checkpoint itself, not the round state nor a rank's ("rank<r>").
bool own_section(std::string_view name) {
  if (name == kParallelSection) return false;
  if (name.size() <= 4 || name.substr(0, 4) != "rank") return true;
  return name.find_first_not_of("0123456789", 4) != std::string_view::npos;
}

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
        for (int r = 0; r < ranks.size(); ++r) parts.push_back(rank_checkpoint(file, r));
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
  if (!found) {  // a fresh run's state
    shared = Shared{};
    shared.ranks = ranks.size();
    shared.round_steps = round_steps;
  }
  shared = decode(agent::BinaryReader(ranks.broadcast(encode(shared)), "parallel-training state"));
  if (ranks.root()) run->truncate_metrics(shared.episodes);
  return shared;
}

void checkpoint(const Trainer& trainer, RunFolder* run, const dist::Ranks& ranks,
                const Shared& shared, bool periodic) {
  agent::CheckpointFile own;
  trainer.save(own);
  const auto all = ranks.gather(own.serialize());
  if (!ranks.root()) return;
  std::vector<agent::CheckpointFile> files;
  for (int r = 0; r < ranks.size(); ++r) {
    files.push_back(
        agent::CheckpointFile::parse(all[size_t(r)], "checkpoint of rank " + std::to_string(r)));
  }
  agent::CheckpointFile file = compose_checkpoint(files);
  file.add_section(std::string(kParallelSection), encode(shared));
  run->write_checkpoint(file.serialize(), shared.episodes, periodic);
}

}  // namespace

void write_transition(std::string& out, bool merge, std::span<const float> s, double a, double r,
                      std::span<const float> s1, bool done, int steps, bool demo) {
  auto put = [&out](const void* p, size_t n) { out.append(static_cast<const char*>(p), n); };
  const uint8_t head[4] = {uint8_t(uint8_t(merge) | uint8_t(demo) << 1), uint8_t(done),
                           uint8_t(steps), uint8_t(s.size())};
  put(head, 4);
  put(&a, 8);
  put(&r, 8);
  put(s.data(), s.size() * sizeof(float));
  put(s1.data(), s1.size() * sizeof(float));
}

void insert_transitions(Trainer& learner, const std::string& bytes, int rank, bool learns_merge,
                        bool learns_traffic, int64_t& merge_owed, int64_t& traffic_owed) {
  std::vector<float> s, s1;
  size_t at = 0;
  while (at < bytes.size()) {
    if (bytes.size() - at < 20)
      throw Error("transitions of rank " + std::to_string(rank) + ": cut short");
    const auto* head = reinterpret_cast<const uint8_t*>(bytes.data() + at);
    const bool merge = (head[0] & 1) != 0, demo = (head[0] & 2) != 0, done = head[1] != 0;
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
    if (!(merge ? learns_merge : learns_traffic)) continue;
    if (learner.remember(merge, s, a, r, s1, done, steps, demo))
      ++(merge ? merge_owed : traffic_owed);
  }
}

agent::CheckpointFile compose_checkpoint(const std::vector<agent::CheckpointFile>& ranks) {
  RM_ASSERT(ranks.size() >= 2, "compose_checkpoint: 2 ranks or more");
  agent::CheckpointFile file;
  for (const auto& name : ranks[0].section_names())
    file.add_section(name, ranks[size_t(owner_of(name))].payload(name));
  for (size_t r = 0; r < ranks.size(); ++r) {
    agent::CheckpointFile rest;
    for (const auto& name : ranks[r].section_names())
      if (owner_of(name) != int(r)) rest.add_section(name, ranks[r].payload(name));
    agent::BinaryWriter w;
    w.write_string(rest.serialize());
    file.add_section(rank_section(int(r)), std::move(w));
  }
  return file;
}

std::string rank_checkpoint(const agent::CheckpointFile& file, int r) {
  auto rd = file.section(rank_section(r));
  const auto rest = agent::CheckpointFile::parse(
      rd.read_string("rank checkpoint"), file.source() + ", section '" + rank_section(r) + "'");
  rd.expect_end();
  agent::CheckpointFile mine;
  for (const auto& name : file.section_names()) {
    if (!own_section(name)) continue;
    mine.add_section(name, owner_of(name) == r ? file.payload(name) : rest.payload(name));
  }
  return mine.serialize();
}

std::vector<int64_t> round_shares(int64_t total, const std::vector<int64_t>& owed, StepCost cost) {
  RM_ASSERT(total >= 0 && !owed.empty() && cost.num > 0 && cost.den > 0,
            "round_shares: a total, one rank or more and a positive step cost");
  // loads in units of 1/den update: rank r starts at owed[r] * den, a step adds num;
  // g(L) = sum floor(max(0, L - start[r]) / num): the smallest level L with g(L) >= total
  std::vector<int64_t> start;
  for (int64_t o : owed) start.push_back(o * cost.den);
  auto g = [&](int64_t level) {
    int64_t sum = 0;
    for (int64_t s0 : start) sum += std::max<int64_t>(0, level - s0) / cost.num;
    return sum;
  };
  int64_t lo = *std::min_element(start.begin(), start.end()), hi = lo + total * cost.num;
  while (lo < hi) {
    const int64_t mid = lo + (hi - lo) / 2;
    if (g(mid) >= total) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  std::vector<int64_t> shares;
  int64_t rest = total;
  for (int64_t s0 : start) {
    shares.push_back(std::max<int64_t>(0, lo - 1 - s0) / cost.num);
    rest -= shares.back();
  }
  // what the level below leaves, a step each to the ranks below the level, in rank order
  while (rest > 0) {
    for (size_t r = 0; r < start.size() && rest > 0; ++r) {
      if (start[r] < lo) {
        ++shares[r];
        --rest;
      }
    }
  }
  return shares;
}

LoopEnd train_parallel(Trainer& trainer, RunFolder* run, const config::Config& config,
                       const dist::Ranks& ranks, const ParallelOptions& options,
                       const LoopHooks& hooks) {
  if (options.round_steps < 1) throw ConfigError("train --round-steps: must be at least 1");
  if (ranks.size() < 2) throw ConfigError("train: parallel training needs at least 2 ranks");
  const int n = ranks.size(), rank = ranks.rank();
  const bool learns_merge = rank == learner_of(true), learns_traffic = rank == learner_of(false);
  trainer.set_rank_stream(rank);
  std::string transitions;
  trainer.set_transition_sink([&transitions](bool merge, std::span<const float> s, double a,
                                             double r, std::span<const float> s1, bool done,
                                             int steps, bool demo) {
    write_transition(transitions, merge, s, a, r, s1, done, steps, demo);
  });
  Shared shared;
  shared.ranks = n;
  shared.round_steps = options.round_steps;
  if (options.resume) shared = resume(trainer, run, ranks, options.round_steps);
  trainer.set_episodes_total(std::numeric_limits<int64_t>::max());
  const int64_t total = config.train.episodes;
  const int64_t every = config.train.checkpoint_every;
  const StopSignals stop;
  auto my_actor = [&] {
    return learns_merge     ? trainer.actor_parameters(true)
           : learns_traffic ? trainer.actor_parameters(false)
                            : std::string();
  };
  // each rank takes the other learners' actors
  auto take_actors = [&](const std::vector<std::string>& actors) {
    if (!learns_merge) trainer.set_actor_parameters(true, actors[size_t(learner_of(true))]);
    if (!learns_traffic) trainer.set_actor_parameters(false, actors[size_t(learner_of(false))]);
  };
  // the updates this rank owes for the last round's transitions
  auto learn_owed = [&] {
    trainer.learn(learns_merge ? shared.merge_owed : 0, learns_traffic ? shared.traffic_owed : 0);
    shared.merge_owed = shared.traffic_owed = 0;
  };
  take_actors(ranks.all_gather(my_actor()));
  while (shared.episodes < total) {
    // the round: the updates owed, then this rank's share of the env steps
    const int64_t share = round_shares(int64_t(n) * options.round_steps, shared.owed(),
                                       step_cost(shared))[size_t(rank)];
    learn_owed();
    Report mine;
    transitions.clear();
    const uint64_t merge_decays = trainer.merge_agent().noise().decays();
    const uint64_t traffic_decays = trainer.traffic_agent().noise().decays();
    const int64_t vehicle_steps = trainer.vehicle_steps();
    for (; mine.env_steps < share || trainer.in_episode(); ++mine.env_steps) {
      trainer.step();
      if (trainer.episode_finished()) mine.records.push_back(trainer.last_episode());
    }
    mine.vehicle_steps = trainer.vehicle_steps() - vehicle_steps;
    mine.transitions = std::move(transitions);
    mine.actor = my_actor();
    mine.merge_decays = int64_t(trainer.merge_agent().noise().decays() - merge_decays);
    mine.traffic_decays = int64_t(trainer.traffic_agent().noise().decays() - traffic_decays);
    mine.stop = stop.raised();
    const auto all = ranks.all_gather(encode(mine));

    // every rank reads the round in rank order: the learners store its transitions; rank 0
    // numbers its episodes and writes them
    bool stop_now = false;
    const int64_t before = shared.episodes;
    std::vector<std::string> actors;
    int64_t merge_owed = 0, traffic_owed = 0;
    shared.round_env_steps = shared.round_vehicle_steps = 0;
    for (int r = 0; r < n; ++r) {
      Report rep = decode_report(all[size_t(r)], r);
      stop_now |= rep.stop;
      actors.push_back(std::move(rep.actor));
      if (r != rank) trainer.decay_noise(rep.merge_decays, rep.traffic_decays);
      shared.round_env_steps += rep.env_steps;
      shared.round_vehicle_steps += rep.vehicle_steps;
      insert_transitions(trainer, rep.transitions, r, learns_merge, learns_traffic, merge_owed,
                         traffic_owed);
      for (auto& e : rep.records) {
        shared.steps += e.steps;
        e.episode = ++shared.episodes;
        e.global_step = shared.steps;
        if (!ranks.root()) continue;
        run->append_metrics(e);
        if (hooks.on_episode) hooks.on_episode(e);
      }
    }
    take_actors(actors);
    shared.merge_owed = ranks.sum(learns_merge ? merge_owed : 0);
    shared.traffic_owed = ranks.sum(learns_traffic ? traffic_owed : 0);
    ++shared.rounds;
    const bool finished = shared.episodes >= total;
    if (finished) learn_owed();  // the last round's updates, before the last checkpoint
    const bool periodic = shared.episodes / every != before / every || finished;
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
