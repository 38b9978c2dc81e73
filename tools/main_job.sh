#!/usr/bin/env bash
# The main job, from a fresh clone: installs what is missing, builds, then runs the embedded
# default (configs/quickstart.toml): a short three-vehicle self-play training run, best-checkpoint
# selection, the standard test of the best controller next to the ideal tables, and the plots.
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
  echo "== training: $config -> $run"
  "$bin" train --config "$config" --out "$run"
fi
echo "== best-controller selection"
"$bin" select "$run" --finalists 3
echo "== ideal tables"
"$bin" ideal --config "$run/config.toml" --out "$run/test"
echo "== standard test of the best controller"
"$bin" test --config "$run/config.toml" --ego "checkpoint:$run/best.ckpt" --out "$run/test" --jobs "$jobs"
echo "== plots"
/usr/bin/python3 tools/plot_training.py "$run"
/usr/bin/python3 tools/plot_tables.py "$run/test" --selection "$run/selection.csv" --out "$run/plots"
cat <<MSG

Done. In $run:
  metrics.csv, training.png        training curves (moving mean and cumulative average of returns)
  selection.csv, best.ckpt         every checkpoint's score and the best controller
  finalists.csv                    the 3 best re-tested on the full standard test (they decide)
  test/tables.md, test/summary.json the standard test of best.ckpt (collision frequency per gap,
                                   excess over the ideal tables and over the best achievable)
  test/bounds.csv                  per cell: the fewest collisions any controller can have, and
                                   how many more best.ckpt had
  test/ideal.md                    the ideal tables of the same grid
  plots/*.png                      the tables as heatmaps (ideal-unavoidable cells marked), the
                                   excess over the best achievable, and the per-checkpoint plot
MSG
