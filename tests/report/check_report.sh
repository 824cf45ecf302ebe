#!/bin/sh
# Opens the sample report in headless Chromium and checks that every plot rendered
# (tests/report/stage.cmake).   check_report.sh REPORT_SAMPLE WORKDIR
# Chromium (Debian package `chromium`) is installed with apt-get when missing and running as
# root; otherwise the test fails under CI (CI=true) and is skipped visibly (exit 77) elsewhere.
set -u
sample=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"

no_browser() {
  if [ "${CI:-}" = "true" ]; then
    echo "FAIL: $1 (CI=true: the browser check is required)" >&2
    exit 1
  fi
  echo "SKIP: $1 (not under CI: reported as skipped, not passed)" >&2
  exit 77
}

if ! command -v chromium >/dev/null 2>&1; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "installing chromium (apt-get, log in $work/apt.log)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium \
      >"$work/apt.log" 2>&1 ||
      { DEBIAN_FRONTEND=noninteractive apt-get update -q >>"$work/apt.log" 2>&1 &&
        DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends chromium \
          >>"$work/apt.log" 2>&1; } ||
      no_browser "apt-get could not install chromium; see $work/apt.log"
  fi
  command -v chromium >/dev/null 2>&1 || no_browser "chromium is not installed (Debian package chromium)"
fi

"$sample" "$work/report.html" || exit 1

# The report sits in an iframe of a probe page whose script measures every plot after layout
# and writes the result into its own DOM, which --dump-dom prints. File pages may read each
# other only with --allow-file-access-from-files (the report itself has no script).
cat >"$work/probe.html" <<'HTML'
<!DOCTYPE html>
<html><body>
<iframe id="r" src="report.html" style="width:1200px;height:3000px"></iframe>
<pre id="result">pending</pre>
<script>
document.getElementById('r').onload = function () {
  var d = this.contentDocument, out = [];
  var figs = d.querySelectorAll('figure.plot');
  out.push('figures ' + figs.length);
  figs.forEach(function (f) {
    var svg = f.querySelector('svg');
    if (!svg) { out.push('plot ' + f.dataset.plot + ' nosvg'); return; }
    var box = svg.getBoundingClientRect();
    var len = 0, drawn = 0;
    svg.querySelectorAll('path').forEach(function (p) {
      var l = p.getTotalLength ? p.getTotalLength() : 0;
      if (l > 0) { len += l; drawn++; }
    });
    var data = svg.querySelectorAll('g[id*="gnuplot_plot_"]').length;
    out.push('plot ' + f.dataset.plot + ' w ' + Math.round(box.width) + ' h ' +
             Math.round(box.height) + ' paths ' + drawn + ' length ' + Math.round(len) +
             ' series ' + data);
  });
  document.getElementById('result').textContent = out.join('\n');
};
</script>
</body></html>
HTML

profile=$(mktemp -d "$work/chromium-profile.XXXXXX")
flags="--headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking
  --disable-component-update --disable-sync --user-data-dir=$profile"
# shellcheck disable=SC2086
timeout 120 chromium $flags --allow-file-access-from-files --virtual-time-budget=10000 \
  --dump-dom "file://$work/probe.html" >"$work/probe_dom.html" 2>"$work/chromium.log" ||
  { echo "FAIL: chromium --dump-dom failed; see $work/chromium.log" >&2; rm -rf "$profile"; exit 1; }
rm -f "$work/report.png"
# shellcheck disable=SC2086
timeout 120 chromium $flags --hide-scrollbars --window-size=1200,3000 \
  --screenshot="$work/report.png" "file://$work/report.html" >>"$work/chromium.log" 2>&1 ||
  { echo "FAIL: chromium --screenshot failed; see $work/chromium.log" >&2; rm -rf "$profile"; exit 1; }
rm -rf "$profile"

python3 "$here/check_report.py" "$work/report.html" "$work/probe_dom.html" "$work/report.png"
