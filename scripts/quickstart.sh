#!/usr/bin/env bash
# The README's quick start, from a fresh clone on Debian/Ubuntu:
#   scripts/quickstart.sh run    install what is missing, build (release), run the main example case
#   scripts/quickstart.sh test   install what is missing, build, run every test (release, then the
#                                ASan+UBSan build; HSDPM_SKIP_ASAN=1 skips the sanitizer pass)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-run}

bash scripts/install-deps.sh
jobs=$(nproc 2> /dev/null || echo 2)
cmake --preset release > /dev/null
cmake --build --preset release -j "$jobs"

case "$mode" in
  run)
    case_file=configs/examples/pour_2400.json
    build/release/bin/hsdpm run "$case_file" --out runs/quickstart --overwrite
    ;;
  test)
    ctest --preset release -j "$jobs"
    if [ "${HSDPM_SKIP_ASAN:-0}" != 1 ]; then
      cmake --preset asan > /dev/null
      cmake --build --preset asan -j "$jobs"
      ctest --preset asan -j "$jobs"
    fi
    ;;
  *)
    echo "usage: $0 run|test" >&2
    exit 2
    ;;
esac
