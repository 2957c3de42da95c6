#!/usr/bin/env bash
# The HTML report of a tiny run and of a results file made from it, opened by headless Chromium
# (Debian's chromium): the DOM has every table, chart (the results file's bar chart too) and
# picture, every image decodes with a non-zero size, the page logs no console message, and a
# screenshot is kept (BUILD_DIR/report_screenshot.png, a person looks at it). Without chromium it says so and passes. Usage: test_report.sh WINNAV_BINARY SOURCE_DIR BUILD_DIR
set -euo pipefail
trap 'echo "FAIL: line $LINENO: $BASH_COMMAND"' ERR
W="$1"
BUILD="$3"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
CHROMIUM=$(command -v chromium || true)

# A tiny world, a predictor and a WIN agent on its predicted map: two iterations each.
run() { "$@" > "$T/log.txt" 2>&1 || { tail -20 "$T/log.txt"; echo "FAIL: $*"; exit 1; }; }
run "$W" world generate --out "$T/world" --houses 4 --seed 2
run "$W" features build --data "$T/world" --kind semantic --out "$T/world/features/sem.hdf5"
run "$W" locality train --data "$T/world" --features sem --epochs 2 --max-train-paths 8 --hidden 32 --out "$T/runs/loc"
printf '[PAD]\n[UNK]\n[CLS]\n[SEP]\nwalk\nthe\n' > "$T/vocab.txt"
run "$W" train --data "$T/world" --features sem --agent win-vlnbert --locality "$T/runs/loc" --iterations 2 \
    --validate-every 1 --max-eval 6 --vocab "$T/vocab.txt" --out "$T/runs/win"
# A results file of the run, as docs/results holds them: its table and bar chart join the page.
run "$W" results collect --out "$T/tiny_results.json" --caption "the tiny results" --run "tiny WIN=$T/runs/win"
run "$W" report --runs "$T/runs" "$T/tiny_results.json" --out "$T/report" --episodes 2 --locality-views 2
grep -q 'the tiny results' "$T/report/report.md"
grep -q 'img/tiny_results_sr.svg' "$T/report/report.md"
grep -q '1 results files' "$T/log.txt"
# A file that is not a results file, and a results file with a malformed row: one error line
# naming the file (and the field), exit 1, and no OUT folder (nor its staging folder) left behind.
report_fails() {  # report_fails OUT MESSAGE INPUT...
  local out="$1" message="$2"; shift 2
  if "$W" report --runs "$@" --out "$out" > "$T/bad.txt" 2>&1; then echo "FAIL: $* was accepted"; exit 1; fi
  grep -qF "$message" "$T/bad.txt" || { cat "$T/bad.txt"; echo "FAIL: expected '$message'"; exit 1; }
  [ ! -e "$(dirname "$out")/.$(basename "$out").partial" ] || { echo "FAIL: a staging folder was left"; exit 1; }
}
report_fails "$T/bad_report" "vocab.txt: a file, and not a results file" "$T/vocab.txt"
python3 -c "import json, sys; r = json.load(open(sys.argv[1])); del r['rows'][0]['sr']; json.dump(r, open(sys.argv[2], 'w'))" \
  "$T/tiny_results.json" "$T/broken_results.json"
report_fails "$T/bad_report" "broken_results.json: field 'rows'[0]" "$T/broken_results.json"
[ ! -e "$T/bad_report" ] || { ls -R "$T/bad_report"; echo "FAIL: a failed report left $T/bad_report"; exit 1; }
# A report that fails over an earlier one leaves that one as it was.
before=$(cd "$T/report" && find . -type f -exec md5sum {} + | sort)
report_fails "$T/report" "broken_results.json: field 'rows'[0]" "$T/runs" "$T/broken_results.json"
[ "$(cd "$T/report" && find . -type f -exec md5sum {} + | sort)" = "$before" ] || { echo "FAIL: a failed report changed the earlier one"; exit 1; }
grep -q 'report: .*index.html' "$T/log.txt"
test -s "$T/report/index.html" -a -s "$T/report/report.md"
# The Markdown names what the page shows.
grep -q '^| runs/win\|^| win' "$T/report/report.md"
grep -q 'img/.*\.png' "$T/report/report.md"
# A world given as well as read from the runs' configs is one world, however its path is spelled.
run "$W" report --runs "$T/runs" "$T/world/../world" --out "$T/report2" --episodes 1 --locality-views 1
[ "$(grep -c 'report: adjacency of' "$T/log.txt")" = 1 ] || { cat "$T/log.txt"; echo "FAIL: one world shown twice"; exit 1; }

if [ -z "$CHROMIUM" ]; then
  echo "skipped: no chromium (apt-get install chromium; scripts/setup.sh installs it)"
  exit 0
fi
browse() {  # browse PAGE OUT_DOM OUT_LOG [more flags]: the DOM after load, console on stderr
  local page="$1" dom="$2" log="$3"; shift 3
  timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run \
    --user-data-dir="$T/profile" --enable-logging=stderr --v=0 --virtual-time-budget=5000 "$@" \
    --dump-dom "file://$page" > "$dom" 2> "$log"
}
# Chromium logs every console message, at any level, as "CONSOLE(line)": the report writes none,
# so any one is an error (an exception, a resource that failed, console.error).
console_errors() { grep -E 'CONSOLE' "$1" || true; }

# The check itself catches a console error and an image that does not decode.
cat > "$T/broken.html" <<'HTML'
<!DOCTYPE html><html><body><img src="data:image/png;base64,AAAA">
<script>console.error("broken on purpose");
window.addEventListener('load',function(){var i=document.images,ok=0;for(var k=0;k<i.length;k++)
{if(i[k].complete&&i[k].naturalWidth>0)ok++;}document.body.setAttribute('data-images-decoded',ok+'/'+i.length);});</script>
</body></html>
HTML
browse "$T/broken.html" "$T/broken.dom" "$T/broken.log"
[ -n "$(console_errors "$T/broken.log")" ] || { echo "FAIL: a console error went unseen"; cat "$T/broken.log"; exit 1; }
grep -q 'data-images-decoded="0/1"' "$T/broken.dom" || { echo "FAIL: an image that does not decode went unseen"; exit 1; }

browse "$T/report/index.html" "$T/dom.html" "$T/console.log"
errors=$(console_errors "$T/console.log")
[ -z "$errors" ] || { echo "FAIL: console errors: $errors"; exit 1; }
/usr/bin/python3 - "$T/dom.html" <<'PY'
import re, sys
from html.parser import HTMLParser

class Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.body, self.imgs, self.svg_labels = {}, {}, [], []
    def handle_starttag(self, tag, attrs):
        self.tags[tag] = self.tags.get(tag, 0) + 1
        a = dict(attrs)
        if tag == "svg":
            self.svg_labels.append(a.get("aria-label", ""))
        if tag == "body":
            self.body = a
        if tag == "img":
            self.imgs.append(a)

p = Page()
p.feed(open(sys.argv[1]).read())
problems = []
# The agents' table and the predictor's; the loss, success and mIoU charts and an episode graph
# or plan per episode; pictures: 2 locality maps, 2 plans, 2 believed maps, 1 adjacency map.
# The results file adds a table and a bar chart.
if p.tags.get("table", 0) < 3: problems.append("tables: %d, want >= 3" % p.tags.get("table", 0))
if p.tags.get("svg", 0) < 4: problems.append("charts: %d, want >= 4" % p.tags.get("svg", 0))
if not any("SR per row" in l for l in p.svg_labels): problems.append("no bar chart of the results file")
if len(p.imgs) < 7: problems.append("images: %d, want >= 7" % len(p.imgs))
if any(not i.get("src", "").startswith("data:image/png;base64,") for i in p.imgs): problems.append("an image is not embedded")
decoded = p.body.get("data-images-decoded", "")
m = re.fullmatch(r"(\d+)/(\d+)", decoded)
if not m or m.group(1) != m.group(2) or int(m.group(2)) != len(p.imgs):
    problems.append("images decoded: '%s' of %d" % (decoded, len(p.imgs)))
if problems:
    sys.exit("FAIL: " + "; ".join(problems))
print("report DOM: %d tables, %d charts, %d images, all decoded" % (p.tags["table"], p.tags["svg"], len(p.imgs)))
PY
timeout 120 "$CHROMIUM" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run \
  --user-data-dir="$T/profile" --hide-scrollbars --window-size=1280,2200 --virtual-time-budget=5000 \
  --screenshot="$BUILD/report_screenshot.png" "file://$T/report/index.html" > /dev/null 2>&1
test -s "$BUILD/report_screenshot.png"
echo "report: opened in $("$CHROMIUM" --version 2>/dev/null | head -1); screenshot $BUILD/report_screenshot.png"
