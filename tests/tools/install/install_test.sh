#!/usr/bin/env bash
# `cmake --install` into a temporary prefix, then the installed `vantage`
# reconstructs the embedded sample with the source and build trees out of
# sight (a private mount namespace lays an empty tmpfs over them, as root),
# so nothing it needs may live there. Checks: only the three programs in
# bin/, nothing of the tests or benchmarks installed, all 11 images
# registered, median rotation error against the ground truth below 0.5 deg.
# With PYTHON_MODULE (its path under the prefix, when tools/python is
# built), that file is installed too and Debian's python3 imports it.
#   install_test.sh SOURCE_DIR BUILD_DIR [PYTHON_MODULE]
set -euo pipefail
source_dir=$(readlink -f "$1")
build_dir=$(readlink -f "$2")
python_module=${3:-}
sample=$source_dir/datasets/sample/fountain-P11
work=$(mktemp -d "${TMPDIR:-/tmp}/vantage_install_XXXXXX")
trap 'rm -rf "$work"' EXIT

fail() {
  echo "install_test: FAILED: $*" >&2
  exit 1
}

cmake --install "$build_dir" --prefix "$work/prefix" >"$work/install.log"
installed=$(cd "$work/prefix" && find . -type f | sort | tr '\n' ' ')
expected=$(printf '%s\n' ./bin/vantage ./bin/vantage-ba ./bin/vantage-full \
  ./share/vantage/plot_cost_time.py ${python_module:+"./$python_module"} | sort | tr '\n' ' ')
[ "$installed" = "$expected" ] || fail "installed '$installed', expected '$expected'"
if [ -n "$python_module" ]; then
  (cd "$work" && PYTHONPATH="$work/prefix/$(dirname "$python_module")" \
    /usr/bin/python3 -c 'import vantage, sys; sys.exit(not vantage.__file__.startswith(sys.argv[1]))' \
    "$work/prefix/") || fail "python3 does not import vantage from $work/prefix"
fi

# Everything the run reads is copied out of the source tree first.
cp -r "$sample/images" "$work/images"
cp -r "$sample/gt" "$work/gt"
read -r fx fy cx cy < <(awk 'NR == 1 {fx = $1; cx = $3} NR == 2 {fy = $2; cy = $3}
  END {print fx, fy, cx, cy}' "$sample/K.txt")

run='cd "$WORK" && PATH="$WORK/prefix/bin:/usr/bin:/bin" &&
  vantage reconstruct images -o out --intrinsics "$K" --threads 2 --quiet &&
  vantage evaluate out --gt gt --json evaluation.json >/dev/null'
export WORK=$work K="$fx,$fy,$cx,$cy"
if [ "$(id -u)" -eq 0 ] && unshare -m --propagation private true 2>/dev/null; then
  hide="mount -t tmpfs -o size=1m none '$source_dir'"
  case "$build_dir" in "$source_dir"/*) ;; *) hide="$hide && mount -t tmpfs -o size=1m none '$build_dir'" ;; esac
  unshare -m --propagation private bash -c "$hide && [ ! -e '$sample' ] && $run" ||
    fail "the installed vantage failed with the sources hidden (see above)"
  echo "install_test: ran with $source_dir and $build_dir hidden"
else
  echo "install_test: not root or no unshare: ran with the sources in place"
  bash -c "$run" || fail "the installed vantage failed (see above)"
fi

python3 - "$work" <<'EOF'
import json, sys
work = sys.argv[1]
report = json.load(open(f'{work}/out/report.json'))
evaluation = json.load(open(f'{work}/evaluation.json'))
registered = report['models'][0]['registered_images']
median = evaluation['summary']['median_rotation_deg']
print(f'install_test: {registered} images registered, median rotation error '
      f'{median:.3f} deg')
if registered != 11 or not median < 0.5:
    sys.exit('install_test: FAILED: expected 11 images and < 0.5 deg')
EOF
