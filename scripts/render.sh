#!/usr/bin/env bash
# Sets up, builds and runs protrude. With no arguments it renders the built-in
# generated city with protruded-exact and says where the PNG went; any arguments are
# passed on (e.g. `scripts/render.sh --view street`, `scripts/render.sh compare`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
. scripts/env.sh
exec cargo run --quiet -p protrude-cli -- "$@"
