"""Real RAPID files from public repositories (tests/interpreter/corpus, MANIFEST.tsv) pass
``check`` without an unknown RobotWare built-in.

The only errors allowed are names that the programs take from modules their repositories do
not publish (tool data of the station, a gripper module); they are listed with the reason, so
that any other error (an unknown instruction, function, type, or a signature mismatch of a
built-in) fails the test.
"""

from __future__ import annotations

import collections
import re
from pathlib import Path

import pytest
from rapidinterp.checker import check_sources
from rapidinterp.signals import parse_signals

CORPUS = Path(__file__).parent / "corpus"

# Data the programs use and their repositories do not contain: tool data defined in the
# RobotStudio station's other modules (the SortingProductionLine and YuMi repositories publish
# only the program modules).
EXTERNAL = {
    "smc_gripper": "tooldata of the station (not in the repository)",
    "servo": "tooldata of the station (not in the repository)",
    "vaccumone": "tooldata of the station (not in the repository)",
}


def _groups() -> dict[str, dict[str, str]]:
    groups: dict[str, dict[str, str]] = collections.defaultdict(dict)
    for line in (CORPUS / "MANIFEST.tsv").read_text(encoding="utf-8").splitlines():
        if line.startswith("#") or not line.strip():
            continue
        name, group, _repo, _path, commit, licence = line.split("\t")
        assert re.fullmatch(r"[0-9a-f]{40}", commit), name
        assert licence.split()[0] in ("MIT", "BSD-3-Clause"), name
        text = (CORPUS / name).read_text(encoding="utf-8", errors="replace")
        for g in group.split(","):
            groups[g][name] = text
    return groups


GROUPS = _groups()


def test_corpus_is_large_enough() -> None:
    files = {f for g in GROUPS.values() for f in g}
    assert len(files) >= 20
    assert len({f.split("__")[0] for f in files}) >= 5  # repositories


@pytest.mark.parametrize("group", sorted(GROUPS))
def test_corpus_checks_without_unknown_builtins(group: str) -> None:
    signals = None
    if group.startswith("VInRoS_ABB_RS"):
        path = CORPUS / "VInRoS_ABB_RS.signals"
        signals = parse_signals(path.read_text(encoding="utf-8"), str(path))
    errors = check_sources(GROUPS[group], signals=signals)
    unexpected = []
    for e in errors:
        m = re.search(r"unknown data '(\w+)'", e.message)
        if m and m.group(1).lower() in EXTERNAL:
            continue
        unexpected.append(e.format())
    assert not unexpected, "\n".join(unexpected)


def test_an_unknown_instruction_is_still_an_error() -> None:
    # The corpus test would pass vacuously if check accepted anything: it does not.
    errs = check_sources({"m.mod": "MODULE m\nPROC main()\n  SetDOO doX, 1;\nENDPROC\nENDMODULE\n"})
    assert len(errs) == 1 and "unknown procedure 'SetDOO'" in errs[0].message
    assert errs[0].pos is not None and (errs[0].pos.line, errs[0].pos.column) == (3, 3)
