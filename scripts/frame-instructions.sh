#!/usr/bin/env bash
# Counts the CPU instructions one frame of a method costs on a software rasteriser
# (lavapipe), with valgrind: a cost that does not move with the machine's load, where
# a frame's time on a shared host moves by a quarter from run to run. Use it to decide
# between two shaders on lavapipe; a real GPU is timed with `protrude bench`.
#
#   scripts/frame-instructions.sh [PROTRUDE-BINARY] METHOD SCENE VIEW [WxH]
#
# e.g. `scripts/frame-instructions.sh protruded-exact city street 400x300`. SCENE is a
# bench scene (box, block, city, helsinki, a scene file). The frame's count is the
# difference between a bench of three timed frames and one of one, halved, so the
# scene's loading, the pipelines' compilation and the readback frame cancel; both run
# once first, under valgrind too, to fill Mesa's shader cache (valgrind's CPU is not
# the host's, so its cache entries are its own). Prints "METHOD SCENE VIEW SIZE: N
# million instructions a frame". Needs valgrind (apt install valgrind); takes a minute.
# A method that times several contenders (protruded-aux) counts all of them.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/debug/protrude
if [[ $# -ge 1 && -x "$1" && ! "$1" =~ ^protruded|^mesh|^hybrid ]]; then
  bin=$1
  shift
fi
if [[ $# -lt 3 ]]; then
  sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
method=$1 scene=$2 view=$3 size=${4:-400x300}
command -v valgrind >/dev/null || { echo "frame-instructions: valgrind is not installed (apt install valgrind)" >&2; exit 1; }
[[ -x $bin ]] || { echo "frame-instructions: no $bin: build it (cargo build -p protrude-cli) or name one" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
mkdir -p "${XDG_RUNTIME_DIR:=$out/xdg}"
export XDG_RUNTIME_DIR
count() {
  valgrind --tool=cachegrind --cache-sim=no --cachegrind-out-file=/dev/null "$bin" bench --scene "$scene" \
    --sizes "$size" --no-truth --methods "$method" --views "$view" --frames "$1" --warmup 0 --scaling-sides none \
    --out "$out/$1" 2>&1 | sed -n 's/.*I *refs: *//p' | tr -d ,
}
count 1 >/dev/null
one=$(count 1)
three=$(count 3)
[[ -n $one && -n $three ]] || { echo "frame-instructions: the bench did not run under valgrind" >&2; exit 1; }
echo "$method $scene $view $size: $(( (three - one) / 2000000 )) million instructions a frame"
