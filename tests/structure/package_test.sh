#!/usr/bin/env bash
# The CMake package: `cmake --install` into a fresh prefix, then a 20-line consumer project is
# configured and built against that prefix alone and run: it steps a three-vehicle episode.
# Usage: package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
for f in bin/rampmerge lib/cmake/rampmerge/rampmergeConfig.cmake include/rampmerge/env/merge_env.hpp \
         include/rampmerge/rampmerge/version.hpp lib/librampmerge_env.a; do
  [ -e "$tmp/prefix/$f" ] || { echo "package_test: $f was not installed"; exit 1; }
done
cmake -S "$src/tests/structure/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
      -DCMAKE_BUILD_TYPE=Release > "$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/consumer" -j 2 > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
out=$("$tmp/consumer/consumer" "$src/configs/three_vehicle.toml" 2>&1)
echo "$out"
case "$out" in
  success\ after\ *|collision\ after\ *) echo "package_test: ok" ;;
  *) echo "package_test: the consumer did not step an episode"; exit 1 ;;
esac
"$tmp/prefix/bin/rampmerge" --version
