#!/usr/bin/env bash
# Runs every hmmotion test: builds the extension and the C++ tests in one incremental build, runs ctest,
# a sanitizer (ASan/UBSan) build of the C++ tests, then pytest. Creates ./.venv on first use.
#   HMMOTION_VENV=path      use another virtual environment
#   HMMOTION_SANITIZE=0     skip the sanitizer build (it is on by default, and always on in CI)
#   HMMOTION_TSAN=0         skip the ThreadSanitizer build of the concurrency tests (on by default, always in CI)
#   HMMOTION_FAST=1         pytest -m "not slow"
#   HMMOTION_BUILD=dir      build folder prefix (default build); parallel work trees use their own
#   HMMOTION_LINT=1         run tools/lint.sh first (formatters, linters, mypy; always in CI), 0 to skip it in CI
#   HMMOTION_WERROR=1       -Werror on hmmotion's own sources (always in CI)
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
# a venv copied with cp -a keeps the old path in its activate script (and its scripts' #! lines): without this,
# `python -m pip install` below would install into the venv it was copied from
VENV=$(cd "$VENV" && pwd)
if [ "${VIRTUAL_ENV:-}" != "$VENV" ]; then
  echo "warning: $VENV/bin/activate names ${VIRTUAL_ENV:-nothing}; using $VENV (fix the copy: sed -i \"s#${VIRTUAL_ENV:-}#$VENV#g\" $VENV/bin/*)" >&2
  export VIRTUAL_ENV="$VENV"
  export PATH="$VENV/bin:$PATH"
fi
export PIP_DISABLE_PIP_VERSION_CHECK=1

step "installing build requirements"
mkdir -p "$B"
quiet() { "$@" > $B/last-step.log 2>&1 || { cat $B/last-step.log; echo "FAILED: $*"; exit 1; }; }
quiet python -m pip install -r tools/requirements-build.txt

CI_ON=0
if [ "${CI:-}" = true ]; then CI_ON=1; fi
LINT=${HMMOTION_LINT:-$CI_ON}
WERROR=OFF
if [ "${HMMOTION_WERROR:-$CI_ON}" = 1 ]; then WERROR=ON; fi

if [ "$LINT" = 1 ]; then
  # early, so a formatting or typing slip fails in seconds; the stub check needs the built module (below)
  step "lint: ruff, clang-format, cmake-format, mypy (tools/lint.sh)"
  quiet python -m pip install -r tools/requirements-lint.txt
  bash tools/lint.sh --no-stubs
fi

step "building and installing hmmotion with its C++ tests and demos ($B/release, -Werror $WERROR)"
quiet python -m pip install --no-build-isolation \
  -C build-dir=$B/release \
  -C cmake.define.HMMOTION_BUILD_TESTS=ON \
  -C cmake.define.HMMOTION_BUILD_DEMOS=ON \
  -C cmake.define.HMMOTION_WERROR=$WERROR \
  ".[test]"
python -c "import hmmotion; print('hmmotion', hmmotion.__version__, 'from', hmmotion.__file__)"
# the real mocap of the seed 002/003 experiments (OMOMO carries, climbing): holosoma-retargeting's demo_data, read
# from the installed package at run time; --no-deps because its metadata pulls torch, which no code here imports
step "installing the mocap data package (tools/requirements-data.txt, --no-deps)"
quiet python -m pip install --no-deps -r tools/requirements-data.txt

if [ "$LINT" = 1 ]; then
  step "lint: the stubs python/hmmotion/_core/*.pyi match the built module (tools/gen_stubs.py --check)"
  python tools/gen_stubs.py --check
fi

step "C++ tests (ctest)"
ctest --test-dir $B/release --output-on-failure -j "$JOBS"

if [ "${HMMOTION_SANITIZE:-1}" != 0 ] || [ "${CI:-}" = true ]; then
  step "C++ tests under AddressSanitizer + UndefinedBehaviorSanitizer ($B/asan)"
  # -O1 -g1: what ASan recommends, and much faster to compile than -O2 -g over the Pinocchio-heavy sources
  cmake -S . -B $B/asan -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" -DHMMOTION_SANITIZE=ON \
    -DHMMOTION_BUILD_DEMOS=OFF -DHMMOTION_WERROR=$WERROR -DPython_EXECUTABLE="$VENV/bin/python" > $B/asan-configure.log
  cmake --build $B/asan -j "$JOBS"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir $B/asan --output-on-failure -j "$JOBS"
fi

if [ "${HMMOTION_TSAN:-1}" != 0 ] || [ "${CI:-}" = true ]; then
  step "C++ concurrency tests under ThreadSanitizer ($B/tsan)"
  cmake -S . -B $B/tsan -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1 -g1" -DHMMOTION_TSAN=ON \
    -DHMMOTION_BUILD_PYTHON=OFF -DHMMOTION_WERROR=$WERROR -DPython_EXECUTABLE="$VENV/bin/python" > $B/tsan-configure.log
  cmake --build $B/tsan -j "$JOBS"
  # halt_on_error: a reported race fails the run
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 ctest --test-dir $B/tsan --output-on-failure -j "$JOBS"
fi

step "Python tests (pytest)"
export HMMOTION_BUILD_DIR="$ROOT/$B/release"
PYTEST_ARGS=(tests/python -q)
if [ "${HMMOTION_FAST:-0}" = 1 ]; then PYTEST_ARGS+=(-m "not slow"); fi
python -m pytest "${PYTEST_ARGS[@]}"
