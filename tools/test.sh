#!/usr/bin/env bash
# Runs every hmmotion test: builds the extension and the C++ tests in one incremental build, runs ctest,
# a sanitizer (ASan/UBSan) build of the C++ tests, then pytest. Creates ./.venv on first use.
#   HMMOTION_VENV=path      use another virtual environment
#   HMMOTION_SANITIZE=0     skip the sanitizer build (it is on by default, and always on in CI)
#   HMMOTION_TSAN=0         skip the ThreadSanitizer build of the concurrency tests (on by default, always in CI)
#   HMMOTION_FAST=1         pytest -m "not slow"
#   HMMOTION_BUILD=dir      build folder prefix (default build); parallel work trees use their own
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
VENV=${HMMOTION_VENV:-$ROOT/.venv}
JOBS=${HMMOTION_JOBS:-2}
B=${HMMOTION_BUILD:-build}

step() { printf '\n==> %s\n' "$*"; }

if [ ! -x "$VENV/bin/python" ]; then
  step "creating $VENV"
  python3 -m venv "$VENV"
fi
# shellcheck disable=SC1091
. "$VENV/bin/activate"
export PIP_DISABLE_PIP_VERSION_CHECK=1

step "installing build requirements"
mkdir -p "$B"
quiet() { "$@" > $B/last-step.log 2>&1 || { cat $B/last-step.log; echo "FAILED: $*"; exit 1; }; }
quiet python -m pip install -r tools/requirements-build.txt

step "building and installing hmmotion with its C++ tests and demos ($B/release)"
quiet python -m pip install --no-build-isolation \
  -C build-dir=$B/release \
  -C cmake.define.HMMOTION_BUILD_TESTS=ON \
  -C cmake.define.HMMOTION_BUILD_DEMOS=ON \
  ".[test]"
python -c "import hmmotion; print('hmmotion', hmmotion.__version__, 'from', hmmotion.__file__)"

step "C++ tests (ctest)"
ctest --test-dir $B/release --output-on-failure -j "$JOBS"

if [ "${HMMOTION_SANITIZE:-1}" != 0 ] || [ "${CI:-}" = true ]; then
  step "C++ tests under AddressSanitizer + UndefinedBehaviorSanitizer ($B/asan)"
  # -O1 -g1: what ASan recommends, and much faster to compile than -O2 -g over the Pinocchio-heavy sources
  cmake -S . -B $B/asan -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" -DHMMOTION_SANITIZE=ON \
    -DHMMOTION_BUILD_DEMOS=OFF -DPython_EXECUTABLE="$VENV/bin/python" > $B/asan-configure.log
  cmake --build $B/asan -j "$JOBS"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir $B/asan --output-on-failure -j "$JOBS"
fi

if [ "${HMMOTION_TSAN:-1}" != 0 ] || [ "${CI:-}" = true ]; then
  step "C++ concurrency tests under ThreadSanitizer ($B/tsan)"
  cmake -S . -B $B/tsan -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" -DHMMOTION_TSAN=ON \
    -DHMMOTION_BUILD_PYTHON=OFF -DPython_EXECUTABLE="$VENV/bin/python" > $B/tsan-configure.log
  cmake --build $B/tsan -j "$JOBS"
  # halt_on_error: a reported race fails the run
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 ctest --test-dir $B/tsan --output-on-failure -j "$JOBS"
fi

step "Python tests (pytest)"
export HMMOTION_BUILD_DIR="$ROOT/$B/release"
PYTEST_ARGS=(tests/python -q)
if [ "${HMMOTION_FAST:-0}" = 1 ]; then PYTEST_ARGS+=(-m "not slow"); fi
python -m pytest "${PYTEST_ARGS[@]}"
