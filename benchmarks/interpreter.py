"""Benchmark of the RAPID interpreter: parse throughput and statement throughput.

1. Parse: a generated module of 10,000 lines in the style of generated and hand-written
   RAPID (robtarget declarations, PROCs with MoveL/MoveJ, assignments, IF, FOR, FUNCs with
   num math) is parsed by :func:`rapidinterp.parser.parse` (the fast parser); lines/s.
   For comparison the Lark LALR reference parser runs on a tenth of it.
2. Execute: a numeric WHILE loop of simple statements (assignments with float32 arithmetic,
   an IF, Incr) is run; statements/s counts each executed assignment, IF and Incr as one.
3. Execute with simulated I/O: a loop of SetDO, signal reads, Reset and WaitTime with a timer
   interrupt every 0.1 s (for information; no target).

Targets (issue 3): parse >= 20,000 lines/s, execute >= 200,000 simple statements/s. The rates
use process CPU time (the build machine is shared; wall time is printed too).

Run: ``python benchmarks/interpreter.py [--lines 10000] [--iterations 200000] [--repeat 3]``
"""

from __future__ import annotations

import argparse
import time

from rapidinterp.api import load_sources
from rapidinterp.parser import parse, parse_lark


def generated_module(n_lines: int) -> str:
    """A module of about ``n_lines`` lines (exactly, by padding with declarations)."""
    out = ["MODULE BenchMod", "  PERS tooldata tGun := [TRUE,[[173.205,0,200],"
           "[0.866025,0,0.5,0]],[1.2,[0,0,80],[1,0,0,0],0,0,0]];"]
    i = 0
    while len(out) < n_lines * 0.4:
        out.append(f"  CONST robtarget p{i} := [[{500 + i % 50},{i % 30 - 15},{600 + i % 70}],"
                   "[0.707107,0,0.707107,0],[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]];")
        i += 1
    r = 0
    while len(out) < n_lines - 12:
        out += [
            f"  FUNC num Poly{r}(num x, num y, \\num z)",
            "    VAR num acc := 0;",
            f"    acc := {r % 7}.25 * x + Sin(y) * Cos(x) - ATan2(y, x + 1);",
            "    IF Present(z) THEN",
            "      acc := acc + z * z;",
            "    ENDIF",
            "    RETURN acc;",
            "  ENDFUNC",
            f"  PROC Path{r}()",
            "    VAR num k;",
            f"    FOR j FROM 1 TO {r % 5 + 1} DO",
            "      k := Poly0(j, 2 \\z:=3);",
            f"      MoveL Offs(p{r % max(i, 1)}, 0, 0, k), v500, z10, tGun \\WObj:=wobj0;",
            "    ENDFOR",
            f"    MoveJ p{(r + 1) % max(i, 1)}, v1000, fine, tGun;",
            "  ENDPROC",
        ]
        r += 1
    while len(out) < n_lines - 1:
        out.append(f"  VAR num pad{len(out)} := {len(out)};")
    out.append("ENDMODULE")
    return "\n".join(out)


LOOP = """
MODULE Loop
  PROC main()
    VAR num i := 0;
    VAR num x := 0;
    VAR num y := 1;
    VAR num n := 0;
    WHILE i < {n} DO
      i := i + 1;
      x := x + i * 0.5;
      y := y * 0.999 + 0.001;
      IF x > 1000 THEN
        x := x - 1000;
      ENDIF
      Incr n;
    ENDWHILE
    TPWrite "n=" \\Num:=n;
  ENDPROC
ENDMODULE
"""
STATEMENTS_PER_ITERATION = 6  # WHILE test + 3 assignments + IF + Incr (IF body not counted)

# Simulated I/O in a loop: SetDO, a read of the signal as a value, DOutput, a short WaitTime
# (which serves the timer interrupt every 0.1 s, whose TRAP counts).
IO_LOOP = """
MODULE IoLoop
  VAR intnum tick;
  VAR num ticks := 0;
  TRAP count
    Incr ticks;
  ENDTRAP
  PROC main()
    VAR num i := 0;
    VAR num s := 0;
    CONNECT tick WITH count;
    ITimer 0.1, tick;
    WHILE i < {n} DO
      i := i + 1;
      SetDO doGun, 1;
      s := s + doGun + DOutput(doGun);
      Reset doGun;
      WaitTime 0.01;
    ENDWHILE
    IDelete tick;
    TPWrite "s=" \\Num:=s;
  ENDPROC
ENDMODULE
"""
IO_STATEMENTS_PER_ITERATION = 6  # WHILE test, :=, SetDO, :=, Reset, WaitTime


def best(fn, repeat: int) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """Best (cpu, wall) seconds of ``repeat`` runs."""
    cpu, wall = [], []
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        fn()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return min(cpu), min(wall)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=10_000)
    ap.add_argument("--iterations", type=int, default=200_000)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()

    src = generated_module(a.lines)
    n_lines = src.count("\n") + 1
    cpu, wall = best(lambda: parse(src, "bench.mod"), a.repeat)
    print(f"parse (fast parser):  {n_lines} lines, {cpu:.3f} s cpu ({wall:.3f} s wall): "
          f"{n_lines / cpu:,.0f} lines/s   target >= 20,000")
    small = generated_module(a.lines // 10)
    m = small.count("\n") + 1
    cpu_l, wall_l = best(lambda: parse_lark(small, "bench.mod"), 1)
    print(f"parse (Lark LALR):    {m} lines, {cpu_l:.3f} s cpu ({wall_l:.3f} s wall): "
          f"{m / cpu_l:,.0f} lines/s   (reference parser, used for error messages)")
    cpu_c, _ = best(lambda: load_sources({"bench.mod": src}), 1)
    print(f"load (parse + check + compile): {n_lines / cpu_c:,.0f} lines/s")

    prog = load_sources({"loop.mod": LOOP.format(n=a.iterations)})
    cpu, wall = best(lambda: prog.run("main"), a.repeat)
    stmts = a.iterations * STATEMENTS_PER_ITERATION
    assert prog.lines[-1] == f"n={a.iterations}", prog.lines
    print(f"execute: {stmts:,} statements, {cpu:.3f} s cpu ({wall:.3f} s wall): "
          f"{stmts / cpu:,.0f} statements/s   target >= 200,000")

    n_io = max(a.iterations // 20, 1)
    prog = load_sources({"io.mod": IO_LOOP.format(n=n_io)})
    cpu, wall = best(lambda: prog.run("main"), a.repeat)
    assert prog.lines[-1] == f"s={2 * n_io}", prog.lines
    stmts = n_io * IO_STATEMENTS_PER_ITERATION
    print(f"execute with I/O (SetDO, reads, WaitTime, timer TRAP): {stmts:,} statements, "
          f"{cpu:.3f} s cpu ({wall:.3f} s wall): {stmts / cpu:,.0f} statements/s")


if __name__ == "__main__":
    main()
