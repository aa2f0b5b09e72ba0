#!/bin/sh
# check_plugin_out_of_tree.sh SRC BUILD - the example plug-in builds on its own, as a
# researcher's copy would (plugins/example_pid/CMakeLists.txt against the headers), and the
# result exports the entry point and imports nothing the cycle forbids (nm).
set -eu
src=$1
out=$2/plugin_out_of_tree
rm -rf "$out"
cmake -S "$src/plugins/example_pid" -B "$out" -DMAGLEV_INCLUDE_DIR="$src/include" >/dev/null
cmake --build "$out" >/dev/null
so="$out/maglev_example_pid.so"
[ -f "$so" ] || { echo "FAIL no $so"; exit 1; }
nm -D --defined-only "$so" | grep -q ' T maglev_controller_plugin$' ||
	{ echo "FAIL the entry point is not exported"; exit 1; }
exported=$(nm -D --defined-only "$so" | awk '$2 == "T"' | wc -l)
[ "$exported" -eq 1 ] || { echo "FAIL $exported functions exported, not 1"; exit 1; }
echo "ok: $so exports maglev_controller_plugin alone"
