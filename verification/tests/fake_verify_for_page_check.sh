#!/bin/sh
# A stand-in for jamscale-verify in the test of check_results_page.cmake: three claims, and a
# page whose rows are a.one, b.two@hard (a labelled row of b.two) and b.two_morex (not a row of
# b.two_more), so the check must name b.two_more and only it.
case "$1" in
  --list) printf 'a.one\nb.two\nb.two_more\n' ;;
  --results-markdown)
    printf '# page\n\n| claim | measured |\n|---|---|\n| a.one | 1 |\n| b.two@hard | 2 |\n| b.two_morex | 3 |\n' > "$2" ;;
  *) exit 2 ;;
esac
