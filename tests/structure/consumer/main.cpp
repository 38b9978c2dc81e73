// Steps one three-vehicle episode of the standard test through an installed rampmerge.
#include <cstdio>

#include "config/config.hpp"
#include "env/world.hpp"
#include "scenario/scenario.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  using namespace rampmerge;
  const config::Config cfg = config::load_config(argv[1]);  // configs/three_vehicle.toml
  env::World world = env::make_world(cfg);
  world.env->reset(
      scenario::test_scenario(cfg, {25.0, 60.0, 0.0}, config::TrafficPolicy::kConstant), 1);
  const double accel[3] = {1.0, 0.0, 0.0};
  while (!world.env->done()) world.env->step(accel);
  std::printf("%s after %d steps\n", std::string(reward::to_string(world.env->outcome())).c_str(),
              world.env->steps());
  return 0;
}
