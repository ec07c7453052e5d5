#!/usr/bin/env bash
# Sets up and runs the whole test suite. GPU tests run on Vulkan (lavapipe) and GL
# (llvmpipe); both are required here, so a missing driver fails rather than skips.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
. scripts/env.sh
export PROTRUDE_REQUIRE_BACKENDS="${PROTRUDE_REQUIRE_BACKENDS-vulkan,gl}"
exec cargo test --workspace "$@"
