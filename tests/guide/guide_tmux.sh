#!/usr/bin/env bash
# `strapcal record --guide` driven as a person would see it: in a tmux terminal (120 x 40),
# against strapcal-device replaying a scripted handheld session (the simulator's handheld plan
# with a 20 s initial rest), screens captured every 0.3 s. Checks: the steps appear in order
# (initial rest, poses, done), the coverage count grows, the suggested direction changes, a resize
# redraws cleanly, it stops by itself with exit 0 and prints a fit command that `strapcal fit`
# accepts on the written session. Then a six-face session (never 12 poses) ends at --duration
# with exit 3 and the verdict of what is missing, and TERM=dumb gives one line per event.
# Without tmux: exit 77 (skip) outside CI, failure under CI=true.
# usage: guide_tmux.sh STRAPCAL STRAPCAL-DEVICE
set -euo pipefail
tool=$1
dev=$2
if ! command -v tmux >/dev/null 2>&1; then
  if [ "${CI:-}" = true ]; then
    echo "FAIL: tmux is not installed (scripts/deps.sh installs it)"
    exit 1
  fi
  echo "SKIP: tmux is not installed"
  exit 77
fi
dir=$(mktemp -d)
tm() { tmux -S "$dir/tmux.sock" "$@"; }
devpid=
tmuxpid=
cleanup() {
  if [ -n "$devpid" ]; then kill "$devpid" 2>/dev/null || true; fi
  tm kill-server 2>/dev/null || true
  if [ -n "$tmuxpid" ]; then wait "$tmuxpid" 2>/dev/null || true; fi
  rm -rf "$dir"
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*"
  exit 1
}
# The tmux server runs in the foreground (-D) as this script's child, on its own socket: no
# daemon(3), which needs /dev/null to be a character device (not so in every container).
: >"$dir/empty"
tmux -S "$dir/tmux.sock" -D <"$dir/empty" >"$dir/tmux-server.log" 2>&1 &
tmuxpid=$!
for _ in $(seq 100); do [ -S "$dir/tmux.sock" ] && break; sleep 0.05; done
[ -S "$dir/tmux.sock" ] || fail "the tmux server did not start: $(cat "$dir/tmux-server.log")"
echo "0123456789abcdef0123456789abcdef" >"$dir/key.hex"

start_device() {  # start_device SESSION.csv SPEED
  rm -f "$dir/bus.sock"
  "$dev" --secret-file "$dir/key.hex" --flash "$dir/flash.bin" --bus "sim:$dir/bus.sock" \
    --session "$1" --speed "$2" --stream raw --quiet 2>>"$dir/device.log" &
  devpid=$!
  for _ in $(seq 100); do [ -S "$dir/bus.sock" ] && return 0; sleep 0.05; done
  fail "the device did not come up"
}
stop_device() {
  kill "$devpid" 2>/dev/null || true
  wait "$devpid" 2>/dev/null || true
  devpid=
}

# Runs `strapcal record --guide ARGS` in a detached tmux session; captures the pane every 0.3 s
# into $dir/screens/NNNN.txt until the command has exited; sets rc.
run_guided() {  # run_guided NAME ARGS...
  local name=$1
  shift
  mkdir -p "$dir/$name"
  printf '%q ' "$tool" record --port "sim:$dir/bus.sock" --guide "$@" >"$dir/$name/cmd"
  tm new-session -d -s "$name" -x 120 -y 40 \
    "$(cat "$dir/$name/cmd") ; echo \$? >$dir/$name/rc; sleep 600"
  local n=0
  while [ ! -s "$dir/$name/rc" ] && [ $n -lt 600 ]; do
    n=$((n + 1))
    tm capture-pane -p -t "$name" >"$dir/$name/$(printf %04d $n).txt"
    if [ "$name" = hand ] && [ $n = 25 ]; then tm resize-window -t "$name" -x 90 -y 40; fi
    sleep 0.3
  done
  [ -s "$dir/$name/rc" ] || fail "$name: the guided record did not end"
  tm capture-pane -p -t "$name" >"$dir/$name/final.txt"
  rc=$(cat "$dir/$name/rc")
  tm kill-session -t "$name"
}

# ---- 1. A scripted handheld session that becomes good enough.
"$tool" simulate --plan handheld --seed 4 --save-plan "$dir/hand_plan.json" \
  --out "$dir/unused.csv" -q >/dev/null
python3 - "$dir/hand_plan.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
# The initial rest: 20 s lying still (the guide asks for 10 s; the recorder joins the stream a
# moment after the device starts).
segs = [s for s in p["segments"]]
while "rest_s" in segs[0]:
    segs.pop(0)
p["segments"] = [{"rest_s": 20.0}] + segs
json.dump(p, open(sys.argv[1], "w"), indent=1)
PY
"$tool" simulate --plan "$dir/hand_plan.json" --seed 4 --out "$dir/hand.csv" -q >/dev/null
start_device "$dir/hand.csv" 4
run_guided hand --out "$dir/rec.csv" --duration 400 --initial-rest 10
stop_device
cat "$dir/hand/final.txt"
[ "$rc" = 0 ] || fail "handheld: exit status $rc (expected 0)"
python3 - "$dir/hand" <<'PY'
import glob, re, sys
d = sys.argv[1]
screens = [open(f).read() for f in sorted(glob.glob(d + "/[0-9]*.txt"))]
final = open(d + "/final.txt").read()
def first(pat):
    for i, s in enumerate(screens):
        if re.search(pat, s):
            return i
    return None
i1 = first(r"> step 1  initial rest: keep still: \d+ s of 10 s")
i2 = first(r"> step 2  poses")
i3 = first(r"> step 3  done")
print("screens", len(screens), "step 1 at", i1, "step 2 at", i2, "step 3 at", i3)
assert i1 is not None and i2 is not None, "steps 1 and 2 not both seen"
assert i1 < i2, "step 1 must come before step 2"
assert i3 is None or i2 < i3, "step 2 must come before step 3"
assert "initial rest: done" in final, "the initial rest was not completed"
assert "> step 3  done: target met" in final, "the last screen is not step 3"
cov = [int(m.group(1)) for s in screens for m in [re.search(r"coverage: (\d+) of 26", s)] if m]
nxt = [m.group(1).strip() for s in screens for m in [re.search(r"next: (\S+ \S+ up)", s)] if m]
print("coverage seen:", sorted(set(cov)), "suggestions:", len(set(nxt)))
assert len(cov) > 5 and max(cov) >= 10 and cov[0] < max(cov), "coverage did not grow"
assert len(set(cov)) >= 4, "coverage grew in fewer than 4 steps"
assert len(set(nxt)) >= 4, "the suggested direction changed fewer than 4 times"
assert re.search(r"recorded \d+ samples at \d+ Hz to .* \(target met\)", final), "no target stop"
# After the resize (capture 25) every screen has exactly one header line.
for s in screens[26:]:
    assert s.count("strapcal record --guide") <= 1, "a stale frame after the resize:\n" + s
PY
fitcmd=$(grep -o 'next: strapcal fit .*' "$dir/hand/final.txt" | sed 's/^next: strapcal //')
[ -n "$fitcmd" ] || fail "no fit command printed"
# shellcheck disable=SC2086
"$tool" $fitcmd --lat 45 -q || fail "strapcal $fitcmd refused the guided session"
[ -s "$dir/rec.params.json" ] || fail "the fit wrote no parameters"
# The offline verdict of the written file says the same.
"$tool" inspect "$dir/rec.csv" >"$dir/inspect.txt"
grep -q "target: met" "$dir/inspect.txt" || fail "inspect's verdict differs: $(cat "$dir/inspect.txt")"

# ---- 2. A session never good enough: the six-face protocol ends at --duration.
"$tool" simulate --plan faces --seed 2 --out "$dir/faces.csv" -q >/dev/null
start_device "$dir/faces.csv" 4
run_guided faces --out "$dir/faces_rec.csv" --duration 60 --initial-rest 2
cat "$dir/faces/final.txt"
[ "$rc" = 3 ] || fail "faces: exit status $rc (expected 3: not observable)"
grep -q "end of --duration" "$dir/faces/final.txt" || fail "faces: no end-of-duration line"
grep -q "missing: poses: [0-9]* of 12" "$dir/faces/final.txt" || fail "faces: no missing poses"
[ -s "$dir/faces_rec.csv" ] || fail "faces: the session was not written"

# ---- 3. TERM=dumb: one line per event, no escape codes.
set +e
TERM=dumb "$tool" record --port "sim:$dir/bus.sock" --guide --out "$dir/dumb.csv" --duration 30 \
  --initial-rest 2 >"$dir/dumb.txt" 2>&1
drc=$?
set -e
stop_device
cat "$dir/dumb.txt"
[ "$drc" = 3 ] || fail "TERM=dumb: exit status $drc (expected 3)"
grep -q "step 1 initial rest" "$dir/dumb.txt" || fail "TERM=dumb: no step 1 line"
grep -q "captured " "$dir/dumb.txt" || fail "TERM=dumb: no captured line"
if grep -q $'\x1b' "$dir/dumb.txt"; then fail "TERM=dumb: escape codes in the output"; fi
# One verdict: the block record printed at the end is the one inspect prints for the file.
"$tool" inspect "$dir/dumb.csv" >"$dir/dumb_inspect.txt"
python3 - "$dir/dumb.txt" "$dir/dumb_inspect.txt" <<'PY'
import sys
def block(path, head):
    lines = open(path).read().splitlines()
    i = next(k for k, l in enumerate(lines) if l.startswith(head))
    out = [lines[i][len(head) - len("verdict: "):]]
    for l in lines[i + 1:]:
        if not l.startswith("  "):
            break
        out.append(l)
    return out
rec, ins = block(sys.argv[1], "verdict: "), block(sys.argv[2], "guided-capture verdict: ")
assert rec == ins, "record and inspect disagree:\n" + "\n".join(rec) + "\n--\n" + "\n".join(ins)
print("record and inspect print the same verdict (%d lines)" % len(rec))
PY
echo "guide tmux test: ok"
