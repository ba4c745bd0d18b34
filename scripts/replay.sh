#!/usr/bin/env bash
# The main job: set up if needed (scripts/setup.sh), then replay a bundled field bag through the
# live node graph and show the result: a summary per running gear on stdout, plots and an HTML
# page under out/<bag>/. Arguments go to `soilcomp replay` (see `scripts/replay.sh --help`),
# e.g. `scripts/replay.sh seed000_overload` or `scripts/replay.sh --fast`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh >&2
set +u  # the colcon setup scripts read unset variables
# shellcheck disable=SC1091
source scripts/env.sh
set -u
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( $$ % 100 + 1 ))}"
exec soilcomp replay "$@"
