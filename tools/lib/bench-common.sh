# Shell pieces the benchmarks comparing Vantage with COLMAP share (sourced
# by tools/bench-sfm and tools/bench-completeness). The functions write
# under $out, which the caller sets.

# ensure_packages CMD:PACKAGE...: apt-get installs the packages whose
# command is missing (colmap, jq, /usr/bin/time...).
ensure_packages() {
  local missing=() pair cmd pkg
  for pair in "$@"; do
    cmd=${pair%%:*} pkg=${pair#*:}
    if [[ $cmd == /* ]]; then [ -x "$cmd" ] && continue
    else command -v "$cmd" >/dev/null && continue; fi
    missing+=("$pkg")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  echo "installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
}

# timed NAME CMD...: runs CMD under /usr/bin/time -v, output in $out/NAME.log;
# stops the benchmark if it fails.
timed() {
  local name=$1
  shift
  echo "${bench_name:-bench}: $name: $*"
  mkdir -p "$(dirname "$out/$name")"
  if ! /usr/bin/time -v -o "$out/$name.time" "$@" >"$out/$name.log" 2>&1; then
    echo "${bench_name:-bench}: $name failed; its output:" >&2
    tail -20 "$out/$name.log" >&2
    return 1
  fi
}
wall_s() {  # "Elapsed (wall clock) time (h:mm:ss or m:ss): 1:02.35" -> s
  awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, p, ":"); s = 0
      for (i = 1; i <= n; ++i) s = s * 60 + p[i]; printf "%.1f", s }' "$out/$1.time"
}
peak_mb() {
  awk -F': ' '/Maximum resident set size/ { printf "%.0f", $2 / 1024 }' "$out/$1.time"
}

# best_colmap_model SPARSE_DIR: COLMAP writes one binary model per connected
# component (SPARSE_DIR/0, 1, ...); sets best_model to the one with the most
# registered images, as ours keeps the largest ("" if none), best_images to
# its count, num_models to how many there are, and leaves each one's
# model_analyzer output next to SPARSE_DIR as analyzer-N.log.
best_colmap_model() {
  local logs m n
  logs=$(dirname "$1")
  best_model="" best_images=0 num_models=0
  for m in "$1"/*/; do
    [ -f "$m/cameras.bin" ] || continue
    num_models=$((num_models + 1))
    colmap model_analyzer --path "$m" >"$logs/analyzer-$(basename "$m").log" 2>&1
    n=$(awk -F': ' '/Registered images/ { print $2 + 0 }' "$logs/analyzer-$(basename "$m").log")
    if [ "${n:-0}" -gt "$best_images" ]; then best_model=$m best_images=$n; fi
  done
}

# colmap_model_errors VANTAGE BINARY_MODEL_DIR: "P / Q" with P the mean
# reprojection error over observations (ours in report.json) and Q the mean
# over points of each point's mean (COLMAP's "Mean reprojection error"),
# both computed by `vantage inspect` on the model converted to text, so
# the two tools' models are measured by one definition.
colmap_model_errors() {
  local txt
  txt=$(mktemp -d)
  colmap model_converter --input_path "$2" --output_path "$txt" \
    --output_type TXT >/dev/null 2>&1 &&
    "$1" inspect --json "$txt" 2>/dev/null |
    jq -r '.reconstruction | "\(.mean_reprojection_error_px * 1000 | round / 1000) / \(.mean_point_reprojection_error_px * 1000 | round / 1000)"'
  rm -rf "$txt"
}

# link_images FROM TO: a folder of links to the images of FROM (subfolders
# included, names flattened with '_'), since COLMAP's feature extractor
# tries every file it finds (K.txt, gt/...); sets num_images.
link_images() {
  local from=$1 to=$2 f rel
  mkdir -p "$to"
  num_images=0
  while IFS= read -r -d '' f; do
    rel=${f#"$from"/}
    ln -s "$(realpath "$f")" "$to/${rel//\//_}"
    num_images=$((num_images + 1))
  done < <(find "$from" -type f \( -iname '*.jpg' -o -iname '*.jpeg' -o \
             -iname '*.png' -o -iname '*.tif' -o -iname '*.tiff' \) -print0 | sort -z)
}
