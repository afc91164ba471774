#!/usr/bin/env bash
# `clang-format --dry-run --Werror` (the repository's .clang-format) over the project's C++ files,
# as one test case in RESULTS_DIR/format/clang_format.xml (default $PPOS_BUILD_DIR/test_results):
# it fails, naming the files and the first differences, when a file is not formatted.
# Fix with: git ls-files '*.cpp' '*.hpp' | xargs clang-format -i
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
results="${1:-${PPOS_BUILD_DIR:-$root/build}/test_results}/format"
mkdir -p "$results"
cd "$root"

if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cc')
else  # a source tree without .git
  mapfile -t files < <(find benchmark include src test -name '*.cpp' -o -name '*.hpp' | sort)
fi
log="$results/clang_format.log"
bad=()
for f in "${files[@]}"; do
  clang-format --dry-run --Werror "$f" >>"$log.tmp" 2>&1 || bad+=("$f")
done
mv "$log.tmp" "$log" 2>/dev/null || : >"$log"

/usr/bin/python3 - "$results/clang_format.xml" "${#files[@]}" "$log" "${bad[@]}" <<'PY'
import sys, xml.sax.saxutils as x
out, checked, log, bad = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
case = '<testcase classname="clang_format" name="project_files"'
if bad:
    details = open(log, errors="replace").read()[:20000]
    message = x.quoteattr(f"{len(bad)} of {checked} files not formatted: {', '.join(bad)}")
    case += f"><failure message={message}>{x.escape(details)}</failure></testcase>"
else:
    case += "/>"
with open(out, "w") as f:
    f.write(f'<?xml version="1.0"?>\n<testsuites tests="1" errors="0" failures="{1 if bad else 0}">'
            '<testsuite name="clang_format" tests="1" '
            f'failures="{1 if bad else 0}">{case}</testsuite></testsuites>\n')
print(f"check_format: {checked} files, {len(bad)} not formatted" + (f": {' '.join(bad)}" if bad else ""))
PY
