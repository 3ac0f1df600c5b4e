#!/usr/bin/env python3
"""Where scripts/test.sh spent its time: each stage's build and test wall seconds, and the slowest
tests of every stage (from the JUnit files ctest wrote).

    test_report.py STAGES_TSV [--slowest N]

STAGES_TSV has one line per stage: name, build seconds, test seconds, and the JUnit files of its
test runs (tab-separated; a stage that did not get to its tests has none)."""

import argparse
import sys
import xml.etree.ElementTree as ET


def read_stages(path):
    stages = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            fields = line.rstrip("\n").split("\t")
            if len(fields) < 3:
                continue
            stages.append((fields[0], float(fields[1]), float(fields[2]), fields[3:]))
    return stages


def read_tests(stage, junit_files):
    """(seconds, stage, name, status) of every test case in the JUnit files that exist."""
    tests = []
    for path in junit_files:
        try:
            root = ET.parse(path).getroot()
        except (OSError, ET.ParseError):
            continue
        for case in root.iter("testcase"):
            status = case.get("status", "run")
            if case.find("failure") is not None:
                status = "failed"
            elif case.find("skipped") is not None:
                status = "skipped"
            tests.append((float(case.get("time", 0)), stage, case.get("name", "?"), status))
    return tests


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("stages")
    parser.add_argument("--slowest", type=int, default=10)
    args = parser.parse_args()
    stages = read_stages(args.stages)
    if not stages:
        return 0
    width = max(len(s[0]) for s in stages)
    print(f"{'stage':<{width}}  {'build s':>8}  {'test s':>8}  {'total s':>8}")
    for name, build, test, _ in stages:
        print(f"{name:<{width}}  {build:8.0f}  {test:8.0f}  {build + test:8.0f}")
    print(f"{'all':<{width}}  {sum(s[1] for s in stages):8.0f}  {sum(s[2] for s in stages):8.0f}  "
          f"{sum(s[1] + s[2] for s in stages):8.0f}")
    tests = [t for name, _, _, files in stages for t in read_tests(name, files)]
    if tests:
        print(f"the {min(args.slowest, len(tests))} slowest tests:")
        for seconds, stage, name, status in sorted(tests, reverse=True)[:args.slowest]:
            mark = "" if status == "run" else f"  ({status})"
            print(f"  {seconds:7.1f} s  {stage:<{width}}  {name}{mark}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
