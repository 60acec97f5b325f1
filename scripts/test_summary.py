"""The closing summary of scripts/test.sh: each suite's passed / failed / skipped counts and every skipped test
with its reason, read from the machine-readable reports the runners wrote beside their usual output.

    python scripts/test_summary.py REPORTS_DIR SUITE...

SUITE is pytest (pytest.xml, JUnit), vitest (vitest.json), playwright (playwright.json) or NAME=passed|FAILED
for a step without test counts (the type check). A suite whose report is missing is named as such: the runner
stopped before writing it, so its counts are unknown (its own output above says why).
"""

from __future__ import annotations

import json
import sys
import xml.etree.ElementTree as ET
from pathlib import Path


def pytest_counts(path: Path) -> tuple[dict, list]:
    root = ET.parse(path).getroot()
    suites = [root] if root.tag == "testsuite" else root.findall("testsuite")
    counts, skipped = {"passed": 0, "failed": 0, "skipped": 0}, []
    for suite in suites:
        for case in suite.iter("testcase"):
            name = f"{case.get('classname')}::{case.get('name')}"  # the module path, dotted
            if case.find("failure") is not None or case.find("error") is not None:
                counts["failed"] += 1
            elif (s := case.find("skipped")) is not None:
                counts["skipped"] += 1
                skipped.append((name, (s.get("message") or "no reason given").strip()))
            else:
                counts["passed"] += 1
    return counts, skipped


def vitest_counts(path: Path) -> tuple[dict, list]:
    data = json.loads(path.read_text())
    counts, skipped = {"passed": 0, "failed": 0, "skipped": 0}, []
    for file in data.get("testResults", []):
        for t in file.get("assertionResults", []):
            status = t.get("status")
            if status == "passed":
                counts["passed"] += 1
            elif status == "failed":
                counts["failed"] += 1
            else:  # skipped, pending, todo
                counts["skipped"] += 1
                where = Path(file.get("name", "?")).name
                skipped.append((f"{where} > {t.get('fullName')}", t.get("meta", {}).get("note") or status))
    if data.get("numFailedTestSuites"):  # a file that failed to load has no assertion results
        counts["failed"] += sum(1 for f in data["testResults"] if f.get("status") == "failed"
                                and not f.get("assertionResults"))
    return counts, skipped


def playwright_counts(path: Path) -> tuple[dict, list]:
    data = json.loads(path.read_text())
    counts, skipped = {"passed": 0, "failed": 0, "skipped": 0}, []

    def walk(suite):
        for spec in suite.get("specs", []):
            for t in spec.get("tests", []):
                status = t.get("status")  # expected, unexpected, flaky, skipped
                if status == "skipped":
                    counts["skipped"] += 1
                    why = [a.get("description") for a in t.get("annotations", []) if a.get("type") in ("skip", "fixme")]
                    skipped.append((f"{spec.get('file')}:{spec.get('line')} {spec.get('title')}",
                                    next((w for w in why if w), "no reason given")))
                elif status == "expected":
                    counts["passed"] += 1
                else:  # a flaky test passed only on a retry: count it as failed (retries are 0 here anyway)
                    counts["failed"] += 1
        for child in suite.get("suites", []):
            walk(child)

    for s in data.get("suites", []):
        walk(s)
    counts["failed"] += len(data.get("errors", []))  # errors outside tests (config, web server)
    return counts, skipped


READERS = {"pytest": ("pytest.xml", pytest_counts), "vitest": ("vitest.json", vitest_counts),
           "playwright": ("playwright.json", playwright_counts)}


def main(argv: list[str]) -> int:
    reports, suites = Path(argv[0]), argv[1:]
    all_skipped = []
    print("=== summary ===")
    for suite in suites:
        if "=" in suite:
            name, result = suite.split("=", 1)
            print(f"{name:<11} {result}")
            continue
        file, read = READERS[suite]
        path = reports / file
        try:
            counts, skipped = read(path)
        except (OSError, ValueError, ET.ParseError) as e:
            print(f"{suite:<11} no report ({path.name}: {type(e).__name__}); the runner stopped before writing it")
            continue
        print(f"{suite:<11} {counts['passed']} passed, {counts['failed']} failed, {counts['skipped']} skipped")
        all_skipped += [(suite, name, why) for name, why in skipped]
    print(f"skipped tests ({len(all_skipped)}):" if all_skipped else "skipped tests: none")
    for suite, name, why in all_skipped:
        print(f"  {suite}: {name} — {' '.join(why.split())}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
