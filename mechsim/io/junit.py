"""JUnit XML for CI servers (Jenkins, GitLab, GitHub test reporters): one test case per case,
one per acceptance check; failure messages carry the metric and its threshold."""

from __future__ import annotations

import xml.etree.ElementTree as ET


def _seconds(value: float) -> str:
    return f"{value:.3f}"


def junit_xml(batch) -> str:
    """The JUnit document of a :class:`~mechsim.batch.BatchResult`."""
    suite = ET.Element("testsuite", name="mechsim")
    tests = failures = errors = 0
    for outcome in batch.outcomes:
        case = ET.SubElement(suite, "testcase", classname="mechsim.case", name=outcome.name,
                             time=_seconds(outcome.wall_time_s), file=str(outcome.file))
        tests += 1
        if outcome.status == "failed":
            failures += 1
            failed = [c for c in outcome.checks if not c["passed"]]
            ET.SubElement(case, "failure", type="acceptance", message=f"{len(failed)} acceptance check(s) failed: {outcome.message}")
        elif outcome.status in ("bad input", "crashed"):
            errors += 1
            element = ET.SubElement(case, "error", type=outcome.status.replace(" ", "_"),
                                    message=outcome.message.splitlines()[0] if outcome.message else outcome.status)
            element.text = outcome.message
        if outcome.stderr and outcome.status != "passed":
            ET.SubElement(case, "system-err").text = outcome.stderr
        for check in outcome.checks:
            tests += 1
            name = f"{outcome.name}.{check['signal']}.{check['metric']}"
            element = ET.SubElement(suite, "testcase", classname=f"mechsim.{outcome.name}", name=name, time="0")
            if not check["passed"]:
                failures += 1
                ET.SubElement(element, "failure", type="acceptance",
                              message=f"{check['signal']}: {check['metric']} = {check['value']:.6g}, "
                                      f"limit {check['relation']} {check['limit']:.6g}")
    suite.set("tests", str(tests))
    suite.set("failures", str(failures))
    suite.set("errors", str(errors))
    suite.set("time", _seconds(batch.wall_time_s))
    ET.indent(suite)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(suite, encoding="unicode") + "\n"
