#!/usr/bin/env bash
# The default run's report.html as a browser shows it: runs the default scenario into a scratch
# folder, takes a screenshot of its report with headless chromium and writes it, with the
# report's sizes, to results/report/.
#   scripts/report-screenshot.sh [PROPS]      (default build/props)
set -euo pipefail
cd "$(dirname "$0")/.."
exe="${1:-build/props}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$exe" run scenarios/default.yaml --out "$work/run" --db "$work/props.db" --quiet > /dev/null
mkdir -p results/report
chromium --headless=new --no-sandbox --disable-gpu --hide-scrollbars --window-size=1400,5200 \
  --screenshot="$PWD/results/report/default_report.png" "file://$work/run/report.html" \
  > /dev/null 2>&1
html=$(stat -c %s "$work/run/report.html")
plots=$(du -sb "$work/run/report" | cut -f1)
nplots=$(ls "$work/run/report" | wc -l)
nimages=$(grep -o '<img ' "$work/run/report.html" | wc -l)
shots=$(cat "$work"/run/*.png "$work"/run/moments/*.png 2> /dev/null | wc -c)
cat > results/report/README.md <<END
# The run report

\`scripts/report-screenshot.sh\` runs \`scenarios/default.yaml\` and takes a screenshot of its
\`report.html\` with headless chromium (1400 x 5200 pixels): \`default_report.png\`.

| | bytes |
|---|---:|
| report.html | $html |
| report/ ($nplots plots) | $plots |
| the run's images it shows (of $nimages images on the page) | $shots |
END
echo "report-screenshot: results/report/default_report.png; report.html $html bytes, $nplots plots $plots bytes, $nimages images"
