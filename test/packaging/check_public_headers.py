#!/usr/bin/env python3
"""Packaging check: the installed (public) headers are self-contained.

Usage: check_public_headers.py RESULTS_XML SOURCE_DIR PUBLIC_HEADERS_TXT

PUBLIC_HEADERS_TXT lists the headers that CMakeLists.txt installs (PPOS_PUBLIC_HEADERS, paths
below include/ppos/, one a line; the build writes it). One JUnit case per public header: it
fails when the header is missing or includes a ppos header that is neither installed nor a
message or service header (msg/*.msg, srv/*.srv: generated and installed by catkin).
"""
import pathlib
import re
import sys
import xml.sax.saxutils as xmlesc

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"](ppos/[^>"]+)[>"]', re.M)


def main():
    results, source, listing = sys.argv[1], pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3])
    public = [l.strip() for l in listing.read_text().splitlines() if l.strip()]
    generated = {f"{p.stem}.h" for d in ("msg", "srv") for p in (source / d).glob("*.*")}
    installed = set(public)
    cases = []
    for header in public:
        path = source / "include" / "ppos" / header
        if not path.is_file():
            cases.append((header, f"listed in PPOS_PUBLIC_HEADERS but {path} does not exist"))
            continue
        missing = []
        for included in INCLUDE.findall(path.read_text(errors="replace")):
            name = included[len("ppos/"):]
            if name not in installed and name not in generated:
                missing.append(included)
        cases.append((header, f"includes {', '.join(missing)}, which is not installed "
                              "(add it to PPOS_PUBLIC_HEADERS)" if missing else None))
    failures = sum(1 for _, f in cases if f)
    out = pathlib.Path(results)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w") as f:
        f.write(f'<?xml version="1.0"?>\n<testsuites tests="{len(cases)}" errors="0" '
                f'failures="{failures}"><testsuite name="public_headers" tests="{len(cases)}" '
                f'failures="{failures}">\n')
        for header, failure in cases:
            f.write(f'<testcase classname="public_headers" name={xmlesc.quoteattr(header)}')
            if failure:
                f.write(f"><failure message={xmlesc.quoteattr(failure)}/></testcase>\n")
            else:
                f.write("/>\n")
        f.write("</testsuite></testsuites>\n")
    for header, failure in cases:
        print(f"check_public_headers: {'FAIL' if failure else 'ok  '} {header}"
              + (f": {failure}" if failure else ""))
    print(f"check_public_headers: {len(cases) - failures} of {len(cases)} public headers "
          "self-contained")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
