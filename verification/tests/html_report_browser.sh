#!/bin/bash
# The HTML results page (results_page.hpp results_html) in a real headless browser.
#   html_report_browser.sh JAMSCALE_VERIFY
# Writes two per-claim reports (one consistent, one inconsistent, with a figure each) and a paper
# figure, makes the page with `jamscale-verify --results-html`, and has Chromium run its script
# (--dump-dom: the DOM after the page's script ran) with the URL fragment presets: the rows and
# figures of the other verdict, or of another id, must be hidden, the count must say so, and the
# embedded images must decode (their natural width, written by the page into the DOM, is > 0).
# Exit 0 passed, 1 failed, 77 skipped: no headless Chromium here (Debian chromium-headless-shell
# or chromium; not installed in CI).
set -euo pipefail
verify=$(realpath "$1")
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
browser=""
for b in chromium-headless-shell chromium; do
  command -v "$b" > /dev/null && { browser=$(command -v "$b"); break; }
done
[ -n "$browser" ] || skip "no headless Chromium (Debian package chromium-headless-shell or chromium)"

dir=$(mktemp -d /tmp/jamscale-html-XXXXXX)
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/from/t.one" "$dir/from/t.two" "$dir/from/figures/paper"
row() {  # id verdict measured
  printf '{"id": "%s", "kind": "claim", "relation": "y ~ x^a", "paper_ref": "Table 1", "predicted": {"a": 0.5}, "measured": %s, "error": 0.01, "runtime_s": 1.0, "verdict": "%s", "reason": "a <test> & its reason"}' "$1" "$3" "$2"
}
report() {  # file row
  printf '{"tier": "quick", "theta_e": 0.44, "generated_by": {"program": "jamscale-verify", "version": "0", "git_commit": "abc"}, "claims": [%s]}\n' "$2" > "$1"
}
report "$dir/from/t.one/claim-t.one.json" "$(row t.one consistent 0.5)"
report "$dir/from/t.two/claim-t.two.json" "$(row t.two inconsistent 0.9)"
# A 1 x 1 PNG and a small SVG as the figures.
base64 -d > "$dir/from/figures/claim_t.one.png" <<< 'iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8DwHwAFBQIAX8jx0gAAAABJRU5ErkJggg=='
cp "$dir/from/figures/claim_t.one.png" "$dir/from/figures/claim_t.two.png"
printf '<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><rect width="40" height="20"/></svg>\n' \
  > "$dir/from/figures/paper/fig5a_test.svg"
claims="$dir/claims.toml"
for id in t.one t.two; do
  printf '[[claim]]\nid = "%s"\nkind = "check"\nrelation = "r"\npaper_ref = "p"\npredicts = []\nliterature = ""\nneeds = "n"\n[claim.check]\nexpected = 1.0\ntolerance = 0.5\nreason = "a test"\n[claim.quick]\ncampaign = "none"\npoints = ["p1"]\nx = "x"\ny = "y"\nmodel = "ratio"\nmeasure = "exponent"\n' "$id" >> "$claims"
done
"$verify" --results-html "$dir/page.html" --from "$dir/from" --claims "$claims" > /dev/null ||
  fail "jamscale-verify --results-html failed"

# The page's own script reports whether its images decoded (a check attribute the test reads).
dom() {
  timeout 60 "$browser" --headless --no-sandbox --disable-gpu --virtual-time-budget=2000 \
    --dump-dom "file://$dir/page.html#$1" 2> "$dir/browser.log" || fail "$browser failed: $(tail -3 "$dir/browser.log")"
}
tr_of() { grep -o "<tr[^>]*data-id=\"$2\"[^>]*>" <<< "$1" | head -1; }

d=$(dom "verdict=consistent")
tr_of "$d" t.one | grep -q hidden && fail "#verdict=consistent hid the consistent row: $(tr_of "$d" t.one)"
tr_of "$d" t.two | grep -q hidden || fail "#verdict=consistent showed the inconsistent row: $(tr_of "$d" t.two)"
grep -q '<details id="fig-t.two"[^>]*hidden' <<< "$d" || fail "the inconsistent row's figure is not hidden"
grep -q '<span id="shown">1</span> of 2 rows shown' <<< "$d" || fail "the count does not say 1 of 2: $(grep -o '<span id="shown">[^<]*</span>[^<]*' <<< "$d")"
grep -q 'data-images-decoded="3"' <<< "$d" || fail "not every embedded image decoded: $(grep -o 'data-images-decoded="[0-9]*"' <<< "$d")"

d=$(dom "q=two")
tr_of "$d" t.one | grep -q hidden || fail "#q=two showed t.one"
tr_of "$d" t.two | grep -q hidden && fail "#q=two hid t.two"
grep -q 'a &lt;test&gt; &amp; its reason' <<< "$d" || fail "the reason is not escaped"
echo "passed: $browser ($("$browser" --version 2> /dev/null | head -1))"
