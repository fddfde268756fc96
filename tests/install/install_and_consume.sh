#!/usr/bin/env bash
# install_and_consume.sh BUILD WORK CONSUMER_SRC TRAFFICLOC INTERSECTION
# Installs the edge runtime from BUILD into WORK/prefix, checks that its library links no PCL or
# Embree, builds the consumer against the installed tree twice (CMake package config, then
# pkg-config) and localizes one image of INTERSECTION with each and with the installed
# trafficloc-localize, from a map prepared by TRAFFICLOC.
set -euo pipefail
build="$1" work="$2" consumer="$3" cli="$4" inter="$5"
rm -rf "$work" && mkdir -p "$work"
step() { echo "== $*"; }

step "cmake --install (component runtime)"
cmake --install "$build" --prefix "$work/prefix" --component runtime > "$work/install.log"
lib="$(find "$work/prefix" -name 'libtrafficloc.so' | head -1)"
[[ -n "$lib" ]] || { echo "FAIL: no libtrafficloc.so installed"; exit 1; }
needed="$(readelf -d "$lib" | grep NEEDED | sed 's/.*\[\(.*\)\]/\1/' | tr '\n' ' ')"
echo "libtrafficloc.so needs: $needed"
if ldd "$lib" | grep -Ei 'libpcl|embree'; then echo "FAIL: the runtime links PCL or Embree"; exit 1; fi
for f in include/trafficloc/runtime.hpp share/trafficloc/models/trafficloc_edge.model \
         share/trafficloc/models/centernet/centernet.json bin/trafficloc-localize; do
  [[ -e "$work/prefix/$f" ]] || { echo "FAIL: $f not installed"; exit 1; }
done

step "a map prepared by trafficloc map prepare"
"$cli" map prepare --map "$inter/map.pcd" --out "$work/site.tlmap"

step "consumer via find_package(trafficloc)"
cmake -S "$consumer" -B "$work/consumer-build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$work/consumer-configure.log"
cmake --build "$work/consumer-build" > "$work/consumer-build.log"
"$work/consumer-build/consumer" "$work/site.tlmap" "$inter/images/train_0000.png" 90 | tee "$work/cmake-consumer.txt"
grep -Eq "verdict (ok|uncertain|failed), camera at" "$work/cmake-consumer.txt"

step "consumer via pkg-config"
pc_dir="$(dirname "$(find "$work/prefix" -name trafficloc.pc | head -1)")"
flags="$(PKG_CONFIG_PATH="$pc_dir" pkg-config --cflags --libs trafficloc)"
echo "pkg-config: $flags"
# shellcheck disable=SC2086
g++ -std=c++20 -O1 "$consumer/consumer.cpp" $flags -o "$work/consumer-pc"
"$work/consumer-pc" "$work/site.tlmap" "$inter/images/train_0000.png" 90 | tee "$work/pc-consumer.txt"
cmp <(sed 's/ at .*//' "$work/cmake-consumer.txt") <(sed 's/ at .*//' "$work/pc-consumer.txt")

step "the installed trafficloc-localize"
"$work/prefix/bin/trafficloc-localize" --map "$work/site.tlmap" --image "$inter/images/train_0000.png" --hfov 90 \
  --threads 1 | tee "$work/edge.txt" || [[ $? -eq 3 ]]  # 3: a failed verdict is an answer too
grep -Eq "verdict +(ok|uncertain|failed)" "$work/edge.txt"
echo "ok"
