"""User-facing errors.

Every problem a user can cause (a file that does not parse, an unreachable target, a tooldata
that is not tooldata, an option out of range) is raised as :class:`UserError`. The command line
prints it as ``FILE:LINE:COL: error: MESSAGE``, followed by the source line and a caret where a
position is known, and exits non-zero. Nothing else reaches the user as a traceback.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Characters of a source line shown under a message; longer lines are cut around the column.
SOURCE_WINDOW = 160


@dataclass(frozen=True)
class SourcePos:
    """A position in a user's file: 1-based line and column, as editors count them."""

    file: str | None = None
    line: int | None = None
    column: int | None = None
    source_line: str | None = None

    def prefix(self) -> str:
        """``FILE:LINE:COL`` with whatever parts are known, or an empty string."""
        parts: list[str] = []
        if self.file is not None:
            parts.append(self.file)
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)


class UserError(Exception):
    """A problem in the user's input, reported as one clear message.

    ``message`` says what is wrong in the user's words; ``pos`` says where, if anywhere.
    """

    def __init__(self, message: str, pos: SourcePos | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.pos = pos or SourcePos()

    def format(self) -> str:
        """The full report: ``FILE:LINE:COL: error: MESSAGE`` plus source line and caret."""
        prefix = self.pos.prefix()
        head = f"{prefix}: error: {self.message}" if prefix else f"error: {self.message}"
        lines = [head]
        src = self.pos.source_line
        if src is not None and self.pos.line is not None:
            text = src.rstrip("\r\n").expandtabs(1)
            col = self.pos.column if self.pos.column is not None else 0
            if len(text) > SOURCE_WINDOW:
                # A long line (a 2 MB CSV row) is shown around the column, not in full.
                start = max(0, min(col - 1 - SOURCE_WINDOW // 2, len(text) - SOURCE_WINDOW))
                shown = text[start:start + SOURCE_WINDOW]
                lead = "..." if start > 0 else ""
                tail = "..." if start + SOURCE_WINDOW < len(text) else ""
                text = lead + shown + tail
                col = col - start + len(lead)
            lines.append("".join(c if c.isprintable() else "?" for c in text))
            if col >= 1:
                lines.append(" " * (col - 1) + "^")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.format()
