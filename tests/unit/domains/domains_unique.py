#!/usr/bin/python3
"""Every DDS domain id a test file names belongs to that file alone.

ctest runs the cases of different files (and of one gtest binary) side by side at -j2. Two
files on one domain see each other's samples: a logger takes another campaign's states, a
verdict never comes, a test fails 30 s later for no reason of its own. Domain ids are written as
literals next to the word "domain" (`"--domain", "84"`, `--domain 128`, `domain = 50`,
`domain=63`, `std::to_string(81 + i)` after `"--domain",`); this finds them in every test
source and fails when one id appears in more than one file. Ids above 232 are invalid on
purpose (refusal tests) and do not count.

usage: domains_unique.py SOURCE_DIR
"""

import pathlib
import re
import sys

PATTERNS = [
    re.compile(r'"--domain",\s*"(\d+)"'),
    re.compile(r'"--domain",\s*std::to_string\((\d+)'),
    re.compile(r'--domain[ =](\d+)\b'),
    re.compile(r'\bdomain\s*=\s*(\d+)\b'),
    re.compile(r'\bDOMAIN\s*=\s*(\d+)\b'),
]
# A file that computes its ids (one per case of a matrix) names the ranges it draws from:
# `domain_ranges{{{100, 127}, {131, 139}}}` (inclusive pairs).
RANGES = re.compile(r"domain_ranges\s*\{\s*(\{.*?\})\s*\};", re.S)
PAIR = re.compile(r"\{\s*(\d+)\s*,\s*(\d+)\s*\}")
SUFFIXES = {".cpp", ".hpp", ".sh", ".py", ".js", ".mjs", ".txt"}
MAX_DOMAIN = 232


def domains_in(path: pathlib.Path) -> dict[int, int]:
    """Domain id -> first line number that names it."""
    found: dict[int, int] = {}
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as e:
        sys.exit(f"domains_unique: {path}: {e.strerror}")
    # The whole text at once: a call wrapped by clang-format puts the flag and its value on two
    # lines.
    for pattern in PATTERNS:
        for m in pattern.finditer(text):
            d = int(m.group(1))
            if d <= MAX_DOMAIN:
                line = text.count("\n", 0, m.start(1)) + 1
                found[d] = min(found.get(d, line), line)
    for m in RANGES.finditer(text):
        line = text.count("\n", 0, m.start(1)) + 1
        for p in PAIR.finditer(m.group(1)):
            for d in range(int(p.group(1)), int(p.group(2)) + 1):
                if d <= MAX_DOMAIN:
                    found[d] = min(found.get(d, line), line)
    return found


def main() -> int:
    if len(sys.argv) != 2:
        print("usage: domains_unique.py SOURCE_DIR", file=sys.stderr)
        return 2
    root = pathlib.Path(sys.argv[1])
    tests = root / "tests"
    if not tests.is_dir():
        print(f"domains_unique: {tests}: not a directory", file=sys.stderr)
        return 2
    owners: dict[int, list[tuple[str, int]]] = {}
    files = 0
    for path in sorted(tests.rglob("*")):
        if "node_modules" in path.parts or path.suffix not in SUFFIXES or not path.is_file():
            continue
        if path.resolve() == pathlib.Path(__file__).resolve():
            continue
        files += 1
        for d, line in domains_in(path).items():
            owners.setdefault(d, []).append((str(path.relative_to(root)), line))
    shared = {d: where for d, where in owners.items() if len(where) > 1}
    for d in sorted(shared):
        places = ", ".join(f"{f}:{line}" for f, line in shared[d])
        print(f"domain {d} is named by {len(shared[d])} test files: {places}")
    print(f"{files} test files name {len(owners)} domains; {len(shared)} shared")
    return 1 if shared else 0


if __name__ == "__main__":
    sys.exit(main())
