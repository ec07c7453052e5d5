#!/usr/bin/env bash
# Installs what protrude needs on a fresh Debian/Ubuntu machine, and nothing that
# is already there: Mesa's software Vulkan driver (lavapipe) and GL through EGL
# (llvmpipe), so everything runs without a GPU, and Chromium, whose headless WebGPU
# (on SwiftShader) tests `protrude web`'s page. Idempotent; safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

need=()
# xvfb and the X client libraries winit loads: the viewer's test runs a real window,
# driven by real input events through xdotool (XTest).
# chromium: the web page's test renders in a real browser (Ubuntu's package of that
# name is a snap stub; there, point PROTRUDE_CHROMIUM at a Chromium or Chrome binary).
for pkg in mesa-vulkan-drivers libvulkan1 libegl1 libegl-mesa0 libgl1-mesa-dri \
  xvfb xauth xdotool libx11-6 libx11-xcb1 libxcursor1 libxrandr2 libxi6 libxkbcommon-x11-0 \
  chromium; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if ((${#need[@]})); then
  echo "setup: installing ${need[*]}" >&2
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi

if ! command -v cargo >/dev/null 2>&1; then
  echo "setup: cargo not found; install Rust from https://rustup.rs (1.95 or newer)" >&2
  exit 1
fi

# Dask distributed, pinned, for scripts/tiles-dask.py (a tileset's shards as Dask tasks),
# in a virtual environment of its own under target/ (never the system's Python).
venv=target/dask-venv
if ! "$venv/bin/python" -c "import distributed" >/dev/null 2>&1 \
  || ! cmp -s scripts/requirements-dask.txt "$venv/requirements.txt"; then
  echo "setup: installing Dask distributed into $venv" >&2
  python3 -m venv "$venv" || { echo "setup: python3 cannot make a venv (on Debian: apt install python3-venv)" >&2; exit 1; }
  "$venv/bin/pip" install -q --disable-pip-version-check -r scripts/requirements-dask.txt
  cp scripts/requirements-dask.txt "$venv/requirements.txt"
fi
