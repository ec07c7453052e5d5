#!/usr/bin/env bash
# Sets up and runs the whole test suite. GPU tests run on Vulkan (lavapipe) and GL
# (llvmpipe); both are required here, so a missing driver fails rather than skips.
# The viewer is tested in a real window under Xvfb, the web page in headless Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
. scripts/env.sh
export PROTRUDE_REQUIRE_BACKENDS="${PROTRUDE_REQUIRE_BACKENDS-vulkan,gl}"
# The viewer test needs Xvfb (installed above); fail rather than skip without it.
export PROTRUDE_REQUIRE_DISPLAY="${PROTRUDE_REQUIRE_DISPLAY-1}"
# The web page's test needs Chromium (installed above); fail rather than skip without it.
export PROTRUDE_REQUIRE_BROWSER="${PROTRUDE_REQUIRE_BROWSER-1}"
# The Dask run of a sharded tileset build needs the venv scripts/setup.sh installs.
export PROTRUDE_REQUIRE_DASK="${PROTRUDE_REQUIRE_DASK-1}"
exec cargo test --workspace "$@"
