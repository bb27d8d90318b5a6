#!/usr/bin/env bash
# `cpack` builds vantage's .deb: it holds exactly what `cmake --install`
# installs (under /usr) and depends on the Debian libraries the programs
# are linked against (dpkg-shlibdeps): SuiteSparse, OpenCV, exiv2, SQLite
# (Ceres is a static library in Debian, so it is inside the programs).
# With PYTHON_MODULE (its path under the prefix, when tools/python is
# built), the package holds it under /usr too.
#   deb_test.sh BUILD_DIR [PYTHON_MODULE]
set -euo pipefail
build_dir=$(readlink -f "$1")
python_module=${2:-}
work=$(mktemp -d "${TMPDIR:-/tmp}/vantage_deb_XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() {
  echo "deb_test: FAILED: $*" >&2
  exit 1
}
command -v dpkg-deb >/dev/null || { echo "deb_test: skipped: no dpkg-deb"; exit 0; }

(cd "$build_dir" && cpack -G DEB -B "$work" >"$work/cpack.log" 2>&1) ||
  { cat "$work/cpack.log" >&2; fail "cpack did not build the package"; }
deb=$(ls "$work"/vantage_*.deb 2>/dev/null | head -1)
[ -n "$deb" ] || fail "no vantage_*.deb in $work"

files=$(dpkg-deb -c "$deb" | awk '$1 !~ /^d/ {print $NF}' | sort | tr '\n' ' ')
expected=$(printf '%s\n' ./usr/bin/vantage ./usr/bin/vantage-ba ./usr/bin/vantage-full \
  ./usr/share/vantage/plot_cost_time.py ${python_module:+"./usr/$python_module"} | sort | tr '\n' ' ')
[ "$files" = "$expected" ] || fail "the package holds '$files', expected '$expected'"
depends=$(dpkg-deb -f "$deb" Depends)
for lib in libcholmod3 libopencv-imgcodecs libexiv2 libsqlite3; do
  grep -q "$lib" <<<"$depends" || fail "Depends lacks $lib: $depends"
done
echo "deb_test: $(basename "$deb"): $(du -h "$deb" | cut -f1), Depends: $depends"
