#!/usr/bin/env bash
# One-step set-up for a fresh Debian 12 machine.
#   bash cmake/setup.sh demo   install packages, build (Release), localize the cameras of a
#                              generated intersection with the shipped model (trafficloc demo)
#   bash cmake/setup.sh test   install packages, build (Release), run the whole test suite
#   bash cmake/setup.sh build  install packages and build only
#   bash cmake/setup.sh fuzz   also install cmake/packages-fuzz.txt (clang, libFuzzer), build the
#                              fuzz targets in build-fuzz and write their seeds (docs/fuzzing.md)
# Environment: BUILD_DIR (default: build; build-fuzz for fuzz), JOBS (default: nproc).
set -euo pipefail

mode="${1:-demo}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
jobs="${JOBS:-$(nproc)}"

# Each step says what it does and how long it took.
step_start=0
step() { step_start=$SECONDS; echo "setup: $*"; }
step_done() { echo "setup: done in $((SECONDS - step_start)) s"; }

install_packages() {
  local list="${1:-$root/cmake/packages.txt}" wanted missing=()
  mapfile -t wanted < <(grep -v '^\s*#' "$list" | awk 'NF {print $1}')
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]} == 0)); then
    echo "setup: all ${#wanted[@]} packages already installed"
    return
  fi
  step "installing ${#missing[@]} packages: ${missing[*]}"
  local sudo=""
  if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  step_done
}

# build [TARGET...]: configure, then build the targets (default: everything, tests included).
build() {
  step "configuring $build_dir (Release)"
  cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DTRAFFICLOC_BUILD_TESTS=ON >/dev/null
  step_done
  if (($# > 0)); then step "building $* with $jobs jobs"; else step "building everything (library, tool, tests) with $jobs jobs"; fi
  local targets=()
  for t in "$@"; do targets+=(--target "$t"); done
  cmake --build "$build_dir" --parallel "$jobs" "${targets[@]}"
  step_done
}

case "$mode" in
  build)
    install_packages; build ;;
  demo)
    install_packages; build trafficloc  # only the command line tool: the tests are not needed
    step "running trafficloc demo (writes $build_dir/demo)"
    "$build_dir/trafficloc" demo --out "$build_dir/demo"
    step_done ;;
  test)
    install_packages; build
    cd "$build_dir"
    step "running the test suite"
    ctest --output-on-failure --timeout 900 --parallel "$jobs"
    step_done ;;
  fuzz)
    install_packages; install_packages "$root/cmake/packages-fuzz.txt"
    build_dir="${BUILD_DIR:-$root/build-fuzz}"
    cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DTRAFFICLOC_BUILD_TESTS=ON -DTRAFFICLOC_FUZZ=ON \
      -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++
    cmake --build "$build_dir" --parallel "$jobs" --target trafficloc_fuzz_seeds \
      fuzz_pcd fuzz_ply fuzz_image fuzz_dataset_json fuzz_model_file fuzz_tfjs
    "$build_dir/tests/fuzz/trafficloc_fuzz_seeds" "$build_dir/fuzz/seeds" ;;
  *)
    echo "usage: bash cmake/setup.sh [demo|test|build|fuzz]" >&2; exit 2 ;;
esac
