#!/usr/bin/env python3
"""Counts test cases in JUnit files and prints `N passed, N failed, N skipped`.

Usage: count_test_results.py RESULTS_DIR...  (default build/test_results)

catkin_test_results adds up the `tests` attributes of nested suites (so gtest files count
twice) and counts each rostest twice (the launch wrapper and the gtest node's own results).
Here every <testcase> counts once; a rostest wrapper (rostest-*.xml) counts only when it
failed, which is how a test node that crashed or never ran shows up. Every failed case is
printed, with its file, test name and the start of its message, right before the count,
so that the last lines of a red run say what broke.
Exit status: 0 when something ran and nothing failed.
"""
import pathlib
import sys
import xml.etree.ElementTree as ET


def first_line(case: ET.Element) -> str:
    """The start of a failed case's message: its location and what failed."""
    for tag in ("failure", "error"):
        node = case.find(tag)
        if node is not None:
            # gtest's message starts with file:line, then what failed: keep both.
            lines = [l.strip() for l in (node.get("message") or node.text or "").splitlines()]
            return " ".join(l for l in lines[:2] if l)[:240]
    return ""


def count(results_dirs: list) -> int:
    passed = failed = skipped = 0
    failures = []
    for results_dir in map(pathlib.Path, results_dirs):
        # Name files from the build directory on (build-asan/test_results/...): the same suite
        # runs in several builds.
        base = results_dir.resolve().parent.parent
        for path in sorted(results_dir.rglob("*.xml")):
            label = path.resolve().relative_to(base)
            try:
                root = ET.parse(path).getroot()
            except ET.ParseError as e:
                failed += 1
                failures.append(f"{label}: unreadable results ({e})")
                continue
            wrapper = path.name.startswith("rostest-")
            for case in root.iter("testcase"):
                bad = case.find("failure") is not None or case.find("error") is not None
                skip = case.find("skipped") is not None or case.get("status") == "notrun"
                if wrapper and not bad:
                    continue
                if bad:
                    failed += 1
                    name = f"{label}: {case.get('classname')}.{case.get('name')}"
                    message = first_line(case)
                    failures.append(f"{name}: {message}" if message else name)
                elif skip:
                    skipped += 1
                else:
                    passed += 1
    for f in failures:
        print(f"FAILED {f}")
    print(f"{passed} passed, {failed} failed, {skipped} skipped")
    return 0 if failed == 0 and passed > 0 else 1


if __name__ == "__main__":
    sys.exit(count(sys.argv[1:] or ["build/test_results"]))
