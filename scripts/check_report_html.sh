#!/usr/bin/env bash
# Manual check of a flexdiag report (issue #6; not part of CI, which has no browser): renders REPORT_DIR/report.html
# in headless Chromium (`apt-get install chromium`; $BROWSER overrides) into a PNG, and fails (exit 1) when
# report.html is missing or loads anything from outside, when the browser fails, or when the PNG is missing or
# empty. Look at the PNG afterwards. Usage: scripts/check_report_html.sh REPORT_DIR [OUT.png]
# (default REPORT_DIR/report.png; the window is ${SIZE:-1000,6000} px, enough for a three-channel report).
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: $0 REPORT_DIR [OUT.png]" >&2; exit 2; }
html="$(realpath "$1")/report.html"
png="$(realpath -m "${2:-$1/report.png}")"
browser="${BROWSER:-$(command -v chromium || command -v chromium-browser || command -v google-chrome || true)}"
[ -n "$browser" ] || { echo "no headless browser: apt-get install chromium (or set BROWSER)" >&2; exit 1; }
[ -s "$html" ] || { echo "$html: missing or empty" >&2; exit 1; }
if grep -oE "(src|href)=|<link|<script|@import|url\(|https?://[^'\" ]*" "$html" | grep -v '^http://www.w3.org/2000/svg$'; then
  echo "$html: loads external resources (above)" >&2; exit 1
fi
profile="$(mktemp -d)"
trap 'rm -rf "$profile"' EXIT
rm -f "$png"
if ! timeout 120 "$browser" --headless --no-sandbox --disable-gpu --hide-scrollbars --user-data-dir="$profile" \
     --window-size="${SIZE:-1000,6000}" --screenshot="$png" "file://$html" >"$profile/log" 2>&1; then
  cat "$profile/log" >&2; echo "$browser failed on $html" >&2; exit 1
fi
[ -s "$png" ] || { cat "$profile/log" >&2; echo "$png: missing or empty" >&2; exit 1; }
echo "rendered $html -> $png ($(stat -c %s "$png") bytes)"
