#!/usr/bin/env bash
# Regenerates fixtures/dune-buggy-chassis.toml from fixtures/design/dune-buggy-design.toml.
# Pass --check to verify the committed fixture instead of writing it.
set -euo pipefail
cd "$(dirname "$0")/.."
exec cargo run --release -q -p chassis-design --bin chassis-calibrate -- "$@"
