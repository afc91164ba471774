#!/usr/bin/env python3
"""Counts test cases in the JUnit files catkin writes and prints `N passed, N failed, N skipped`.

catkin_test_results adds up the `tests` attributes of nested suites (so gtest files count
twice) and counts each rostest twice (the launch wrapper and the gtest node's own results).
Here every <testcase> counts once; a rostest wrapper (rostest-*.xml) counts only when it
failed, which is how a test node that crashed or never ran shows up.
Exit status: 0 when something ran and nothing failed.
"""
import pathlib
import sys
import xml.etree.ElementTree as ET


def main(results_dir: str) -> int:
    passed = failed = skipped = 0
    failures = []
    files = sorted(pathlib.Path(results_dir).rglob("*.xml"))
    for path in files:
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            failed += 1
            failures.append(f"{path.name}: unreadable results ({e})")
            continue
        wrapper = path.name.startswith("rostest-")
        for case in root.iter("testcase"):
            bad = case.find("failure") is not None or case.find("error") is not None
            skip = case.find("skipped") is not None or case.get("status") == "notrun"
            if wrapper and not bad:
                continue
            name = f"{path.name}: {case.get('classname')}.{case.get('name')}"
            if bad:
                failed += 1
                failures.append(name)
            elif skip:
                skipped += 1
            else:
                passed += 1
    for f in failures:
        print(f"FAILED {f}")
    print(f"{passed} passed, {failed} failed, {skipped} skipped")
    return 0 if failed == 0 and passed > 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "build/test_results"))
