#!/usr/bin/env bash
# The main job from a fresh clone: installs what is missing, builds, then runs the embedded
# default. Until training lands this is a simulation of the three-vehicle scene with the fixed
# ego policies, so you can see SUMO in the loop and the outcome counts.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$here/tools/install.sh"
cd "$here"
for ego in constant accel brake random; do
  echo "== ego policy: $ego"
  ./build/rampmerge simulate --config configs/three_vehicle.toml --episodes 2000 --ego-policy "$ego"
done
