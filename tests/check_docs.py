#!/usr/bin/env python3
"""The user documentation's own checks: check_docs.py SOURCE_DIR

- README.md is at most 300 lines (what Saccade is, the quick start, what it achieves, links);
- every relative link of README.md, CHANGELOG.md and docs/*.md names a file that exists;
- the files the README links to as the reference exist (docs/ and CHANGELOG.md);
- no development history in the README, docs, scripts or code comments: no "stop N", "round N"
  or dates of work.
"""
import glob
import os
import re
import subprocess
import sys

root = sys.argv[1]
problems = []

readme = open(os.path.join(root, "README.md")).read()
lines = readme.count("\n")
if lines > 300:
    problems.append("README.md has %d lines (at most 300)" % lines)

for doc in ["docs/method.md", "docs/evaluation.md", "docs/devices.md", "docs/testing.md",
            "docs/architecture.md", "CHANGELOG.md"]:
    if not os.path.isfile(os.path.join(root, doc)):
        problems.append("%s is missing" % doc)

pages = ["README.md", "CHANGELOG.md"] + sorted(os.path.relpath(p, root) for p in glob.glob(os.path.join(root, "docs", "*.md")))
for page in pages:
    text = open(os.path.join(root, page)).read()
    for match in re.finditer(r"\]\(([^)#\s]+)(#[^)]*)?\)", text):
        target = match.group(1)
        if re.match(r"[a-z]+:", target):
            continue
        path = os.path.normpath(os.path.join(root, os.path.dirname(page), target))
        if not os.path.exists(path):
            problems.append("%s links to %s, which does not exist" % (page, target))

# History: the repository describes the program as it is. The fuzz corpora are data.
history = re.compile(r"\b(stop|round) [0-9]+\b|\b20[0-9]{2}-[01][0-9]-[0-3][0-9]\b", re.IGNORECASE)
tracked = subprocess.run(["git", "-C", root, "ls-files"], capture_output=True, text=True).stdout.split()
if not tracked:  # not a git checkout: the files on disk
    tracked = [os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs]
for name in tracked:
    if name.startswith(("tests/fuzz/corpus/", "build/", "scripts/data/")) or not name.endswith(
            (".md", ".sh", ".py", ".cpp", ".h", ".txt", ".cmake", ".json", ".yml")):
        continue
    path = os.path.join(root, name)
    if not os.path.isfile(path):
        continue
    for number, line in enumerate(open(path, errors="replace"), 1):
        found = history.search(line)
        if found:
            problems.append("%s:%d: development history (%r): %s" % (name, number, found.group(0), line.strip()[:100]))

for p in problems:
    print(p)
if problems:
    sys.exit(1)
print("docs: README %d lines, %d pages' links resolve, no development history" % (lines, len(pages)))
