"""The evaluator's public names, kept importable from their historical module.

The compiler and runtime live by concern in :mod:`.runtime` (run-time and scope types),
:mod:`.expressions`, :mod:`.routines` (routines, ERROR handlers, calls), :mod:`.statements`
(statements and control flow) and :mod:`.program` (declarations and runs). Design, for speed
(>= 200,000 simple statements/s): the AST is compiled once into closures with every name
resolved to a slot; running is calling closures on Python lists.
"""

from __future__ import annotations

from .program import Program
from .runtime import (
    ABSENT,
    DEFAULT_STEP_BUDGET,
    MAX_RETRIES,
    ModuleScope,
    ParamInfo,
    ProgramExit,
    RoutineCtx,
    RoutineInfo,
    Runtime,
    Symbol,
    start_pos,
)

__all__ = [
    "ABSENT",
    "DEFAULT_STEP_BUDGET",
    "MAX_RETRIES",
    "ModuleScope",
    "ParamInfo",
    "Program",
    "ProgramExit",
    "RoutineCtx",
    "RoutineInfo",
    "Runtime",
    "Symbol",
    "start_pos",
]
