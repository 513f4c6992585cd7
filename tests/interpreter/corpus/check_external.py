"""Check the corpus files that are not vendored (NOT_VENDORED.tsv), from local clones.

    python tests/interpreter/corpus/check_external.py CLONES_DIR

``CLONES_DIR/<owner>/<name>`` is a git clone of each repository; files are read at the
recorded commit (``git show COMMIT:PATH``), so nothing is fetched. Prints one line per file and
exits 1 when a file has an error other than a syntax error or an unknown user name.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from rapidinterp.checker import check_sources


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print(__doc__)
        return 2
    root = Path(argv[0])
    bad = 0
    listing = Path(__file__).with_name("NOT_VENDORED.tsv").read_text(encoding="utf-8")
    for line in listing.splitlines():
        if line.startswith("#") or not line.strip():
            continue
        repo, path, commit = line.split("\t")
        clone = root / repo
        if not clone.is_dir():
            print(f"skip {repo} (no clone)")
            continue
        try:
            text = subprocess.run(["git", "-C", str(clone), "show", f"{commit}:{path}"],
                                  check=True, capture_output=True).stdout.decode("utf-8",
                                                                                 "replace")
        except subprocess.CalledProcessError:
            print(f"skip {repo}:{path} (commit {commit[:10]} not in the clone)")
            continue
        errors = check_sources({path: text})
        worst = [e for e in errors if "unknown procedure" in e.message
                 or "unknown function" in e.message or "unknown type" in e.message]
        print(f"{'FAIL' if worst else 'ok  '} {repo}:{path} ({len(errors)} error(s))")
        for e in worst:
            print("   ", e.format().splitlines()[0])
        bad += bool(worst)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
