#!/usr/bin/env bash
# Benchmarks protrude on a machine with a real GPU, unattended: builds the CLI in
# release, runs `protrude bench` on the generated city and Helsinki at 1920x1080 and
# 3840x2160 on Vulkan (offscreen: no display, no window), and writes
# docs/benchmarks.md with the adapter's name, the date, the tables and the charts
# (copied to docs/benchmarks/). A software rasteriser's run (lavapipe, llvmpipe) is
# marked as such at the top of the page.
#
# Settings, all optional, from the environment:
#   SCENES=city,helsinki         scenes (box, block, city, helsinki or scene files)
#   SIZES=1920x1080,3840x2160    image sizes
#   METHODS=all                  methods
#   VIEWS=standard               views (standard: the five of Table 2)
#   FRAMES=10 WARMUP=3           timed frames per measurement, untimed ones before
#   SCALING_SIDES=256,1024,4096,8192   heightmap sides of the scaling series (or none)
#   SCALING_SIZE=1920x1080       image size of the scaling series
#   TRUTH=1                      0: skip the CPU ground truth (no coverage mismatch)
#   BACKEND=vulkan               wgpu backend
#   OUT=out/gpu-bench            the bench's own output folder
#   DOC=docs/benchmarks.md       the page written (charts beside it, in a folder of its name)
# Any arguments are passed on to `protrude bench`.
#
# e.g. a quick try on a software rasteriser, written outside docs/:
#   SIZES=320x240 SCENES=city SCALING_SIDES=256 DOC=/tmp/bench/benchmarks.md scripts/gpu-bench.sh
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/env.sh

SCENES="${SCENES:-city,helsinki}"
SIZES="${SIZES:-1920x1080,3840x2160}"
METHODS="${METHODS:-all}"
VIEWS="${VIEWS:-standard}"
FRAMES="${FRAMES:-10}"
WARMUP="${WARMUP:-3}"
SCALING_SIDES="${SCALING_SIDES:-256,1024,4096,8192}"
SCALING_SIZE="${SCALING_SIZE:-1920x1080}"
TRUTH="${TRUTH:-1}"
BACKEND="${BACKEND:-vulkan}"
OUT="${OUT:-out/gpu-bench}"
DOC="${DOC:-docs/benchmarks.md}"

if ! command -v cargo >/dev/null; then
  echo "gpu-bench.sh: cargo is not installed (the Rust toolchain builds protrude)" >&2
  exit 1
fi

echo "gpu-bench.sh: building protrude in release" >&2
cargo build --release --quiet -p protrude-cli
protrude="${CARGO_TARGET_DIR:-target}/release/protrude"

truth=()
if [ "$TRUTH" = 0 ]; then
  truth=(--no-truth)
fi
echo "gpu-bench.sh: protrude bench on $SCENES at $SIZES ($BACKEND)" >&2
"$protrude" bench --backend "$BACKEND" --scene "$SCENES" --sizes "$SIZES" --methods "$METHODS" \
  --views "$VIEWS" --frames "$FRAMES" --warmup "$WARMUP" --scaling-sides "$SCALING_SIDES" \
  --scaling-size "$SCALING_SIZE" --out "$OUT" ${truth[@]+"${truth[@]}"} "$@"

# The adapter, as the bench names it in bench.json ("adapter": "...").
adapter="$(sed -n 's/^  "adapter": "\(.*\)",$/\1/p' "$OUT/bench.json" | head -n 1)"
doc_dir="$(dirname "$DOC")"
charts="$(basename "$DOC" .md)"
mkdir -p "$doc_dir/$charts"
for svg in gpu-ms.svg scaling.svg; do
  if [ -f "$OUT/$svg" ]; then
    cp "$OUT/$svg" "$doc_dir/$charts/$svg"
  fi
done

{
  echo "# Benchmarks"
  echo
  case "$adapter" in
    *", Cpu,"* | *llvmpipe* | *lavapipe* | *SwiftShader* | *"Software"*)
      echo "> **Not a real GPU:** this run used a software rasteriser ($adapter);"
      echo "> its times say how the CPU emulates the shaders, not how a GPU runs them."
      echo
      ;;
  esac
  echo "Written by \`scripts/gpu-bench.sh\` on **$adapter**, $(date -u +%Y-%m-%d) (UTC)."
  echo
  # bench.md without its title, its chart links pointing at the copies.
  sed -e '1,2{/^# /d;/^$/d;}' -e "s#](gpu-ms.svg)#]($charts/gpu-ms.svg)#" -e "s#](scaling.svg)#]($charts/scaling.svg)#" \
    "$OUT/bench.md"
} >"$DOC"

echo "gpu-bench.sh: wrote $DOC (charts in $doc_dir/$charts/) in ${SECONDS} s" >&2
