#!/usr/bin/env bash
# Run the whole soilcomp_ros test suite: sets up (scripts/setup.sh, skipped when current), then
# pytest over test/. Extra arguments go to pytest, e.g. `scripts/test.sh -k stress -x`.
# Exits non-zero when a test fails and when no test was collected.
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in
  -h|--help) sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
esac
scripts/setup.sh
# shellcheck disable=SC1091
set +u  # the colcon setup scripts read unset variables
source scripts/env.sh
set -u
# A DDS domain of its own for this run, so that parallel runs on one host do not talk to each other.
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( $$ % 100 + 1 ))}"
status=0
# Two pytest workers: the tests that start graphs (marked slow) one after the other on one of
# them, the ROS-free tests on the other (test/conftest.py); `-n 0` as an argument runs serially.
python -m pytest -n 2 --dist loadgroup "$@" || status=$?
if [ $status = 5 ]; then
  echo "[test] pytest collected no tests: failing" >&2
  exit 1
fi
exit $status
