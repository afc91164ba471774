#!/usr/bin/python3
"""Runs one unittest module and writes its results as JUnit XML, one <testcase> per test, for
catkin's run_tests (catkin_run_tests_target) and scripts/count_test_results.py.

    junit_runner.py RESULT.xml MODULE.py

Why not catkin_add_nosetests: it needs python3-nose, which is unmaintained upstream and gone
from Debian after 12; unittest and xml.etree are in every Python. Exit status 0 when every
test passed (catkin's run_tests.py writes a failing result itself if this file is missing).
"""

import importlib.util
import os
import sys
import time
import traceback
import unittest
import xml.etree.ElementTree as ET


class JUnitResult(unittest.TextTestResult):
    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.cases = []
        self._started = {}

    def startTest(self, test):
        self._started[test.id()] = time.time()
        super().startTest(test)

    def _record(self, test, kind=None, err=None, text=None):
        seconds = time.time() - self._started.get(test.id(), time.time())
        message = text
        if err is not None:
            message = "".join(traceback.format_exception(*err))
        self.cases.append((test.id(), seconds, kind, message))

    def addSuccess(self, test):
        super().addSuccess(test)
        self._record(test)

    def addFailure(self, test, err):
        super().addFailure(test, err)
        self._record(test, "failure", err)

    def addError(self, test, err):
        super().addError(test, err)
        # setUpClass errors come as a _ErrorHolder without timing: recorded all the same.
        self._record(test, "error", err)

    def addSkip(self, test, reason):
        super().addSkip(test, reason)
        self._record(test, "skipped", text=reason)

    def addExpectedFailure(self, test, err):
        super().addExpectedFailure(test, err)
        self._record(test)

    def addUnexpectedSuccess(self, test):
        super().addUnexpectedSuccess(test)
        self._record(test, "failure", text="unexpected success")


def write_junit(path, suite_name, cases):
    failures = sum(1 for c in cases if c[2] == "failure")
    errors = sum(1 for c in cases if c[2] == "error")
    skipped = sum(1 for c in cases if c[2] == "skipped")
    root = ET.Element("testsuite", name=suite_name, tests=str(len(cases)),
                      failures=str(failures), errors=str(errors), skipped=str(skipped),
                      time="%.3f" % sum(c[1] for c in cases))
    for test_id, seconds, kind, message in cases:
        classname, _, name = test_id.rpartition(".")
        case = ET.SubElement(root, "testcase", classname=classname or suite_name, name=name,
                             time="%.3f" % seconds)
        if kind is not None:
            first = (message or "").strip().splitlines()
            node = ET.SubElement(case, kind, message=first[-1] if first else kind)
            node.text = message
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    result_path, module_path = argv[1], os.path.abspath(argv[2])
    name = os.path.splitext(os.path.basename(module_path))[0]
    sys.path.insert(0, os.path.dirname(module_path))
    spec = importlib.util.spec_from_file_location(name, module_path)
    module = importlib.util.module_from_spec(spec)
    cases = []
    try:
        spec.loader.exec_module(module)
        suite = unittest.defaultTestLoader.loadTestsFromModule(module)
        runner = unittest.TextTestRunner(resultclass=JUnitResult, verbosity=2, stream=sys.stdout)
        result = runner.run(suite)
        cases = result.cases
        ok = result.wasSuccessful() and result.testsRun > 0
    except Exception:
        cases = [(name + ".import", 0.0, "error", traceback.format_exc())]
        ok = False
    write_junit(result_path, name, cases)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
