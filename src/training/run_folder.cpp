#include "training/run_folder.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sstream>
#include <vector>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "rampmerge/version.hpp"

namespace rampmerge::training {

namespace fs = std::filesystem;

namespace {

std::string json_string(const std::string& s) {
  std::string r = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') r += '\\';
    r += c;
  }
  return r + "\"";
}

}  // namespace

std::string metrics_row(const EpisodeRecord& r) {
  std::string s;
  s += std::to_string(r.episode) + "," + std::to_string(r.global_step) + "," +
       std::to_string(r.steps) + ",";
  s += std::string(reward::to_string(r.outcome)) + ",";
  s += format::number(r.ego_return) + "," + format::number(r.front_return) + "," +
       format::number(r.traffic_return) + ",";
  s += format::number(r.sigma) + "," + format::number(r.critic_loss) + "," +
       format::number(r.actor_loss) + ",";
  s += format::number(r.traffic_sigma) + "," + format::number(r.traffic_critic_loss) + "," +
       format::number(r.traffic_actor_loss) + ",";
  s += std::to_string(r.merge_updates) + "," + std::to_string(r.traffic_updates) + ",";
  s += std::to_string(r.reactive_vehicles) + ",";
  s += format::number(r.ramp_length_m) + "," + format::number(r.differential_m) + "," +
       format::number(r.gap_m);
  return s;
}

RunFolder::RunFolder(fs::path dir) : dir_(std::move(dir)) {}

RunFolder::RunFolder(RunFolder&& o) noexcept : dir_(std::move(o.dir_)), metrics_(o.metrics_) {
  o.metrics_ = nullptr;
}

RunFolder& RunFolder::operator=(RunFolder&& o) noexcept {
  if (this != &o) {
    if (metrics_) std::fclose(metrics_);
    dir_ = std::move(o.dir_);
    metrics_ = o.metrics_;
    o.metrics_ = nullptr;
  }
  return *this;
}

RunFolder::~RunFolder() {
  if (metrics_) std::fclose(metrics_);
}

RunFolder RunFolder::create(const fs::path& dir, const config::Config& config,
                            const std::string& sumo_version) {
  std::error_code ec;
  if (fs::exists(dir / "config.toml", ec) || fs::exists(dir / "metrics.csv", ec)) {
    throw IoError("'" + dir.string() +
                  "' already holds a training run: pass --resume to continue it, "
                  "or choose another --out");
  }
  fs::create_directories(dir / "checkpoints", ec);
  if (ec) throw IoError("cannot create run folder '" + dir.string() + "': " + ec.message());
  RunFolder f(dir);
  write_file_atomic(f.config_file(), config::to_toml(config));
  std::ostringstream run;
  run << "{\n  \"rampmerge_version\": " << json_string(kVersion)
      << ",\n  \"git_sha\": " << json_string(kGitSha)
      << ",\n  \"sumo_version\": " << json_string(sumo_version) << ",\n  \"seed\": " << config.seed
      << ",\n  \"scene\": " << json_string(std::string(config::to_string(config.scene.kind)))
      << ",\n  \"network\": " << json_string(config.scene.network_dir.string())
      << ",\n  \"config_hash\": " << json_string(config::config_hash(config)) << "\n}\n";
  write_file_atomic(dir / "run.json", run.str());
  write_file_atomic(dir / "metrics.csv", std::string(kMetricsHeader) + "\n");
  f.open_metrics();
  return f;
}

RunFolder RunFolder::open(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir / "config.toml", ec)) {
    throw IoError("'" + dir.string() + "' holds no training run to resume (no config.toml)");
  }
  RunFolder f(dir);
  fs::create_directories(f.checkpoint_dir(), ec);
  // a run killed while it wrote a file left that file's temp copy beside it
  remove_stale_temp_files(dir);
  remove_stale_temp_files(f.checkpoint_dir());
  return f;
}

fs::path RunFolder::checkpoint_file(int64_t episode) const {
  char name[64];
  std::snprintf(name, sizeof name, "ckpt_%010lld.ckpt", static_cast<long long>(episode));
  return checkpoint_dir() / name;
}

std::optional<fs::path> RunFolder::latest_checkpoint(std::string* warn) const {
  std::vector<fs::path> candidates;
  std::error_code ec;
  if (fs::exists(resume_file(), ec)) candidates.push_back(resume_file());
  std::vector<fs::path> periodic;
  if (fs::is_directory(checkpoint_dir(), ec)) {
    for (const auto& e : fs::directory_iterator(checkpoint_dir(), ec)) {
      if (e.path().extension() == ".ckpt") periodic.push_back(e.path());
    }
  }
  std::sort(periodic.rbegin(), periodic.rend());
  candidates.insert(candidates.end(), periodic.begin(), periodic.end());
  for (const auto& p : candidates) {
    try {
      (void)agent::CheckpointFile::read(p);
      return p;
    } catch (const Error& e) {
      if (warn) *warn += std::string(e.what()) + "; ";
    }
  }
  return std::nullopt;
}

void RunFolder::open_metrics() {
  if (metrics_) std::fclose(metrics_);
  const fs::path p = dir_ / "metrics.csv";
  metrics_ = std::fopen(p.c_str(), "a");
  if (!metrics_)
    throw IoError("cannot open '" + p.string() + "' for appending: " + std::strerror(errno));
}

void RunFolder::append_metrics(const EpisodeRecord& r) {
  if (!metrics_) open_metrics();
  const std::string row = metrics_row(r) + "\n";
  if (std::fwrite(row.data(), 1, row.size(), metrics_) != row.size() ||
      std::fflush(metrics_) != 0) {
    throw IoError("cannot write '" + (dir_ / "metrics.csv").string() +
                  "': " + std::strerror(errno));
  }
}

void RunFolder::truncate_metrics(int64_t episodes) {
  if (metrics_) {
    std::fclose(metrics_);
    metrics_ = nullptr;
  }
  const fs::path p = dir_ / "metrics.csv";
  std::error_code ec;
  std::string text = fs::exists(p, ec) ? read_file(p) : std::string(kMetricsHeader) + "\n";
  // keep the header and `episodes` complete rows; a row cut by a kill has no newline
  size_t pos = text.find('\n');
  if (pos == std::string::npos) throw IoError("'" + p.string() + "' has no header line");
  pos += 1;
  for (int64_t i = 0; i < episodes; ++i) {
    const size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {
      throw IoError("'" + p.string() + "' holds only " + std::to_string(i) +
                    " complete rows, the checkpoint " + std::to_string(episodes));
    }
    pos = nl + 1;
  }
  write_file_atomic(p, text.substr(0, pos));
  open_metrics();
}

void RunFolder::set_episodes(int64_t episodes) const {
  config::Config c = config::load_config(config_file());
  c.train.episodes = episodes;
  write_file_atomic(config_file(), config::to_toml(c));
}

void RunFolder::write_checkpoint(const Trainer& trainer, bool periodic) {
  agent::CheckpointFile file;
  trainer.save(file);
  write_checkpoint(file.serialize(), trainer.episodes_done(), periodic);
}

void RunFolder::write_checkpoint(const std::string& bytes, int64_t episodes, bool periodic) {
  if (periodic) write_file_atomic(checkpoint_file(episodes), bytes);
  write_file_atomic(resume_file(), bytes);
}

}  // namespace rampmerge::training
