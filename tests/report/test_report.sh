#!/usr/bin/env bash
# The HTML report of a tiny run, opened by headless Chromium (Debian's chromium): the DOM has
# every table, chart and picture, every image decodes with a non-zero size, the page logs no
# console message, and a screenshot is kept (BUILD_DIR/report_screenshot.png, a person looks at
# it). Without chromium it says so and passes. Usage: test_report.sh WINNAV_BINARY SOURCE_DIR BUILD_DIR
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
run "$W" report --runs "$T/runs" --out "$T/report" --episodes 2 --locality-views 2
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
        self.tags, self.body, self.imgs = {}, {}, []
    def handle_starttag(self, tag, attrs):
        self.tags[tag] = self.tags.get(tag, 0) + 1
        a = dict(attrs)
        if tag == "body":
            self.body = a
        if tag == "img":
            self.imgs.append(a)

p = Page()
p.feed(open(sys.argv[1]).read())
problems = []
# The agents' table and the predictor's; the loss, success and mIoU charts and an episode graph
# or plan per episode; pictures: 2 locality maps, 2 plans, 2 believed maps, 1 adjacency map.
if p.tags.get("table", 0) < 2: problems.append("tables: %d, want >= 2" % p.tags.get("table", 0))
if p.tags.get("svg", 0) < 3: problems.append("charts: %d, want >= 3" % p.tags.get("svg", 0))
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
