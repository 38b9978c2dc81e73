#include "env/world.hpp"

#include "core/rng.hpp"

namespace rampmerge::env {

World make_world(const config::Config& config, sumo::SessionOptions options) {
  World w;
  w.geometry = scenario::load_geometry(config.scene.network_dir);
  options.net_file = w.geometry.net_file;
  // the network's own SUMO inputs (route files of SUMO-driven background traffic)
  const auto net_options = scenario::sumo_options(w.geometry);
  options.extra_args.insert(options.extra_args.begin(), net_options.begin(), net_options.end());
  options.seed = derive_seed(config.seed, "sumo");
  // SUMO's own drivers, when any traffic may be `sumo` (docs/model.md §4)
  if (config::uses_sumo_traffic(config)) {
    options.driver_car_follow_model =
        std::string(config::to_string(config.traffic.sumo_car_follow_model));
  }
  options.step_length_s = config.scene.limits.dt_s;
  w.session = std::make_unique<sumo::SumoSession>(options);
  w.bridge = std::make_unique<sumo::Bridge>(*w.session, w.geometry, config.scene.limits);
  w.env = std::make_unique<MergeEnv>(config, *w.bridge);
  return w;
}

}  // namespace rampmerge::env
