#!/usr/bin/env bash
# The main job, from a fresh clone: installs what is missing, builds, then runs the embedded
# default (configs/quickstart.toml): a short three-vehicle self-play training run whose checkpoints
# are scored beside it, the finalists' selection, the standard test of the best controller next to
# the ideal tables and the brake and constant egos, and the plots.
# Everything lands in one run folder (default runs/quickstart; pass another as $1).
set -euo pipefail
case "${1:-}" in  # --help prints the comment block above
  -h|--help) sed -n '2,/^set /p' "$0" | sed -n 's/^# \{0,1\}//p'; exit 0 ;;
esac
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
run=${1:-$here/runs/quickstart}
bash "$here/tools/install.sh"
cd "$here"
bin=./build/rampmerge
config=configs/quickstart.toml
jobs=$(nproc 2>/dev/null || echo 2)

if [ -f "$run/config.toml" ]; then
  echo "== continuing the training run in $run"
  "$bin" train --out "$run" --resume
else
  echo "== training: $config -> $run (checkpoints scored beside it; the finalists decide best.ckpt)"
  "$bin" train --config "$config" --out "$run"
fi
echo "== ideal tables"
"$bin" ideal --config "$run/config.toml" --out "$run/test"
echo "== standard test of the best controller, next to the brake and constant egos"
"$bin" test --config "$run/config.toml" --ego "checkpoint:$run/best.ckpt" --out "$run/test" --jobs "$jobs" \
  --baselines brake,constant
echo "== plots"
/usr/bin/python3 tools/plot_training.py "$run"
/usr/bin/python3 tools/plot_tables.py "$run/test" --selection "$run/selection.csv" --out "$run/plots"
cat <<MSG

Done. In $run:
  metrics.csv, training.png        training curves (moving mean and cumulative average of returns)
  selection.csv                    every checkpoint's score (scored beside training, on the second core)
  finalists.csv, best.ckpt         the best re-tested on the full standard test; the best of them
  test/tables.md, test/summary.json the standard test of best.ckpt: where it stands (above), collision
                                   frequency per gap, excess over the ideal tables and the best achievable
  test/bounds.csv                  per cell: the fewest collisions any controller can have, and
                                   how many more best.ckpt had
  test/baselines/{brake,constant}  the same test for the two fixed egos
  test/ideal.md                    the ideal tables of the same grid
  plots/*.png                      the tables as heatmaps (ideal-unavoidable cells marked), the
                                   excess over the best achievable, and the per-checkpoint plot
MSG
echo
echo "Where the best controller stands (test/tables.md):"
sed -n '/^| controller |/,/^$/p' "$run/test/tables.md"
