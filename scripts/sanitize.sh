#!/usr/bin/env bash
# Run the tests that exercise the compiled delay-line reads (history, kinks,
# simulate, networks) with the C extension built under AddressSanitizer and
# UndefinedBehaviorSanitizer.  Run by hand from a checkout, in the venv the
# package is installed in:
#
#     bash scripts/sanitize.sh [pytest arguments]
#
# The extension is compiled into a temporary folder that is put first on
# the path (the installed package is left as it is); any sanitizer report
# fails the run.  Needs gcc with libasan and libubsan (Debian: gcc).
set -euo pipefail
cd "$(dirname "$0")/.."
top=$(pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
inc=$(python -c "import sysconfig; print(sysconfig.get_paths()['include'])")
npinc=$(python -c "import numpy; print(numpy.get_include())")
ext=$(python -c "import sysconfig; print(sysconfig.get_config_var('EXT_SUFFIX'))")
# a copy of the package with the sanitized extension in it
cp -r wavecontrol "$work/"
rm -f "$work"/wavecontrol/sim/_reads*.so
gcc -shared -fPIC -O1 -g -fno-omit-frame-pointer -ffp-contract=off \
    -fsanitize=address,undefined -fno-sanitize-recover=undefined \
    -I"$inc" -I"$npinc" wavecontrol/sim/_reads.c \
    -o "$work/wavecontrol/sim/_reads$ext"
asan=$(gcc -print-file-name=libasan.so)
ubsan=$(gcc -print-file-name=libubsan.so)
export PYTHONPATH="$work${PYTHONPATH:+:$PYTHONPATH}"
# python's own allocations are not leaks of the extension
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# from the copy's folder, so that neither the checkout nor an editable
# install shadows it
cd "$work"
LD_PRELOAD="$asan:$ubsan" python - <<PY
import wavecontrol.sim._reads as r
assert r.__file__.startswith("$work"), r.__file__
print("sanitized extension:", r.__file__)
PY
LD_PRELOAD="$asan:$ubsan" python -m pytest -q -p no:cacheprovider \
    --rootdir "$top" "$top/tests/sim/test_history.py" \
    "$top/tests/sim/test_kinks.py" "$top/tests/sim/test_simulate.py" \
    "$top/tests/networks" "$@"
