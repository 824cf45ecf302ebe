#!/usr/bin/env bash
# VM test stage: boots Debian's own kernel under QEMU/TCG with virtme-ng, loads vcan, can-isotp,
# i2c-dev and i2c-stub, runs tests/vm/guest.sh inside, and brings the logs back through an
# --rwdir. Exit: 0 all checks passed, 1 a check failed, 77 skipped (ctest SKIP_RETURN_CODE).
# Where the VM cannot start: in CI (CI=true) that is a failure with a clear message; elsewhere a
# visible skip, never a pass.
# Usage: run.sh BUILD_DIR [GUEST_SCRIPT]   (default guest.sh; guest_dronecan.sh: vm.dronecan_interop)
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build=$(cd "${1:?build dir}" && pwd)
guest=${2:-guest.sh}
work="$build/vm"
[ "$guest" = guest.sh ] || work="$build/vm-${guest%.sh}"
mkdir -p "$work"
t0=$(date +%s)

cannot() {
  echo "VM STAGE CANNOT RUN: $*"
  if [ "${CI:-}" = true ]; then echo "VM stage: FAILED (required in CI)"; exit 1; fi
  echo "VM stage: SKIPPED (not counted as passed)"
  exit 77
}

# Install what the stage needs (idempotent, quiet when present).
need=(qemu-system-x86 linux-image-amd64 busybox-static can-utils i2c-tools python3 python3-venv)
missing=()
for p in "${need[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  [ "$(id -u)" = 0 ] || cannot "missing packages ${missing[*]} and not root to install them"
  echo "vm: installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" \
    >"$work/apt.log" 2>&1 || { tail -5 "$work/apt.log"; cannot "apt-get install failed"; }
fi
venv="$build/vm-venv"
if [ ! -x "$venv/bin/vng" ] || ! "$venv/bin/python" -c 'import udsoncan, isotp, can, dronecan' 2>/dev/null; then
  echo "vm: creating $venv (virtme-ng, udsoncan, can-isotp, python-can, dronecan from PyPI)"
  /usr/bin/python3 -m venv "$venv" && "$venv/bin/pip" install -q virtme-ng udsoncan can-isotp python-can dronecan \
    >"$work/pip.log" 2>&1 || { tail -5 "$work/pip.log"; cannot "pip install failed"; }
fi
kernel=$(ls /boot/vmlinuz-*-amd64 2>/dev/null | sort -V | tail -n 1)
[ -n "$kernel" ] || cannot "no /boot/vmlinuz-*-amd64 (linux-image-amd64)"
[ -x /usr/bin/python3 ] || cannot "no /usr/bin/python3"
command -v qemu-system-x86_64 >/dev/null || cannot "qemu-system-x86_64 not found"
[ "$(id -u)" = 0 ] || cannot "the VM runs the guest as root and needs root here"

logs="$work/logs"
rm -rf "$logs"
mkdir -p "$logs"
echo "vm: booting $kernel under TCG (no KVM: with KVM the guest hangs on these machines)"
PATH="$venv/bin:$PATH" timeout 1200 vng -r "$kernel" --disable-kvm --user root --memory 2G \
  --rwdir="$logs" -- "bash $here/$guest $src $build $logs $venv" </dev/null >"$work/console.log" 2>&1
rc=$?
t1=$(date +%s)
echo "---- guest log"
cat "$logs/guest.log" 2>/dev/null || echo "(no guest log: see $work/console.log)"
echo "----"
if [ "$guest" = guest.sh ]; then echo "BENCH vm_stage_seconds $((t1 - t0)) s"; else echo "BENCH vm_${guest%.sh}_seconds $((t1 - t0)) s"; fi
cat "$logs/bench.txt" 2>/dev/null
if [ ! -f "$logs/result" ]; then
  tail -20 "$work/console.log"
  echo "VM stage: FAILED (the guest did not finish, vng exit $rc)"
  exit 1
fi
passed=$(grep -c '^CHECK .* PASS' "$logs/guest.log" || true)
failed=$(grep -c '^CHECK .* FAIL' "$logs/guest.log" || true)
echo "VM stage: $passed checks passed, $failed failed, $((t1 - t0)) s"
[ "$(cat "$logs/result")" = 0 ] && [ "$failed" = 0 ] && [ "$passed" -gt 0 ]
