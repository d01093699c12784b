#!/usr/bin/env python3
"""What a ctest run did, per label, and every test it skipped with the reason (tools/test.sh).

ctest's own summary names the skipped tests but not why; the reason is in each test's output:
GoogleTest prints the GTEST_SKIP message on the line after "...: Skipped", and the project's
scripts (tools/hosts.sh, tools/netns.sh, tests/foxglove/run_file.mjs) print "skipped: REASON".
ctest's JUnit file (--output-junit) holds both the outcome and the output of every test; the
labels come from `ctest --show-only=json-v1`.

Usage: python3 tools/test_summary.py --test-dir BUILD JUNIT_XML [JUNIT_XML...]   (several runs of one tree)
       python3 tools/test_summary.py --self-test
"""

import argparse
import collections
import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

SCRIPT_SKIP = re.compile(r"\bskipped: (.+)$")
GTEST_SKIP_LINE = re.compile(r": Skipped$")


def skip_reason(output, fallback):
    """The first reason a skipped test's output gives, else ctest's own (e.g. a failed fixture)."""
    lines = [line.strip() for line in output.splitlines()]
    for i, line in enumerate(lines):
        if GTEST_SKIP_LINE.search(line) and i + 1 < len(lines) and lines[i + 1]:
            return lines[i + 1]
        match = SCRIPT_SKIP.search(line)
        if match:
            return match.group(1)
    return fallback or "no reason given"


def read_junit(path):
    """[(name, outcome, reason)] with outcome passed, skipped or failed."""
    results = []
    for case in ET.parse(path).getroot().iter("testcase"):
        name = case.get("name")
        out = case.findtext("system-out") or ""
        skipped = case.find("skipped")
        # ctest writes its reason for not running a test as <skipped message>: only a skip the
        # test asked for (SKIP_RETURN_CODE, SKIP_REGULAR_EXPRESSION) or a disabled test is a skip;
        # a failed fixture or missing files ctest counts as a failure, and so does this.
        message = skipped.get("message", "") if skipped is not None else ""
        if case.get("status") == "run":
            results.append((name, "passed", ""))
        elif skipped is not None and (message.startswith("SKIP_") or message == "Disabled"):
            results.append((name, "skipped", skip_reason(out, message)))
        else:
            results.append((name, "failed", ""))
    return results


def labels_of(test_dir):
    """{test name: [labels]} from ctest's JSON listing."""
    listing = subprocess.run(["ctest", "--test-dir", test_dir, "--show-only=json-v1"], check=True,
                             capture_output=True, text=True).stdout
    out = {}
    for test in json.loads(listing).get("tests", []):
        labels = []
        for prop in test.get("properties", []):
            if prop.get("name") == "LABELS":
                labels = list(prop.get("value", []))
        out[test["name"]] = labels
    return out


def summary(results, labels):
    """The report's lines: a table per label, then the skipped tests grouped by reason."""
    counts = collections.defaultdict(collections.Counter)
    for name, outcome, _ in results:
        for label in labels.get(name) or ["(none)"]:
            counts[label][outcome] += 1
    lines = [f"{'label':<14}{'passed':>8}{'skipped':>9}{'failed':>8}"]
    for label in sorted(counts):
        c = counts[label]
        lines.append(f"{label:<14}{c['passed']:>8}{c['skipped']:>9}{c['failed']:>8}")
    total = collections.Counter(outcome for _, outcome, _ in results)
    lines.append(f"{'all':<14}{total['passed']:>8}{total['skipped']:>9}{total['failed']:>8}")
    by_reason = collections.defaultdict(list)
    for name, outcome, reason in results:
        if outcome == "skipped":
            by_reason[reason].append(name)
    if by_reason:
        lines.append(f"skipped, {total['skipped']} tests:")
        for reason, names in sorted(by_reason.items(), key=lambda item: -len(item[1])):
            # A parameterised test's name ends with its parameter ("  # GetParam() = ..."): cut.
            short = [name.split("  #")[0] for name in names]
            shown = ", ".join(short[:3]) + (f" and {len(short) - 3} more" if len(short) > 3 else "")
            lines.append(f"  {len(names):>4} x {reason}  ({shown})")
    return lines


def self_test():
    assert skip_reason("a.cpp:12: Skipped\nrun inside tools/netns.sh\n[  SKIPPED ] A.b", "x") == \
        "run inside tools/netns.sh"
    assert skip_reason("hosts.sh: skipped: no user namespace\n", "x") == "no user namespace"
    assert skip_reason("", "Fixture dependency failed") == "Fixture dependency failed"
    results = [("A.x", "passed", ""), ("A.y", "skipped", "why"), ("B.z", "skipped", "why"), ("C", "failed", "")]
    lines = summary(results, {"A.x": ["core"], "A.y": ["core"], "B.z": ["net", "core"]})
    assert lines[1].split() == ["(none)", "0", "0", "1"], lines
    assert lines[2].split() == ["core", "1", "2", "0"], lines
    assert lines[-1].strip() == "2 x why  (A.y, B.z)", lines
    print("test_summary: self-test ok")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--test-dir")
    parser.add_argument("junit", nargs="*")
    parser.add_argument("--self-test", action="store_true")
    args = parser.parse_args()
    if args.self_test:
        self_test()
        return 0
    if not args.test_dir or not args.junit:
        parser.error("--test-dir and JUNIT_XML are needed")
    results = [result for path in args.junit for result in read_junit(path)]
    for line in summary(results, labels_of(args.test_dir)):
        print(f"test.sh: {line}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
