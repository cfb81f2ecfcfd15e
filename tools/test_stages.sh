#!/usr/bin/env bash
# make test's three pytest stages (docs/testing.md, its first paragraph).
#
# The DDS integration tests (marker `ros`: real nodes as processes, each file on ROS_DOMAIN_IDs of
# its own, with wall-clock deadlines) run in the foreground at normal priority: DDS_WORKERS (2)
# files at a time, then the ones whose checks are wall-clock timing (marker `solo`) one at a time.
# Much of their time is waiting on the wall clock, so the offline tests (CPU only, no wall-clock
# checks) run beside them at nice 19, in this same session (one autogroup, where nice counts): they
# take only the CPU the DDS tests leave idle, and a node that wakes takes its core back at once.
# Each stage prints its slowest tests; the offline stage's output is printed after the DDS stages,
# whole. The exit status is non-zero when any stage failed; a stop kills the offline stage too.
set -uo pipefail
PY=${1:?usage: tools/test_stages.sh PYTHON}
workers=${DDS_WORKERS:-2}
out=$(mktemp -d "${TMPDIR:-/tmp}/auv-make-test.XXXXXX")
started=$(date +%s)

nice -n 19 "$PY" -m pytest -q -n auto --durations=15 -m "not ros and not slow" \
  --basetemp="$out/offline" tests > "$out/offline.log" 2>&1 &
offline=$!
stop_offline() { pkill -TERM -P "$offline" 2>/dev/null; kill "$offline" 2>/dev/null; rm -rf "$out"; }
trap stop_offline EXIT
trap 'exit 130' INT TERM

"$PY" -m pytest -q -n "$workers" --dist loadfile --durations=15 -m "ros and not solo" --basetemp="$out/dds" tests
dds=$?
"$PY" -m pytest -q --durations=0 -m "ros and solo" --basetemp="$out/solo" tests
solo=$?
wait "$offline"
offline_rc=$?
trap - EXIT INT TERM

echo "== offline tests (-m 'not ros and not slow', beside the DDS stages at nice 19) =="
cat "$out/offline.log"
echo "== make test: DDS $workers files at a time rc=$dds, DDS solo rc=$solo, offline rc=$offline_rc," \
  "$(( $(date +%s) - started )) s =="
rm -rf "$out"
[ "$dds" = 0 ] && [ "$solo" = 0 ] && [ "$offline_rc" = 0 ]
