"""What the command modules share: terminal tables."""

from __future__ import annotations

import sys


def summary_table(rows: list[tuple[str, str]], title: str) -> str:
    """The summary rendered as a terminal table (rich), plain text when not on a terminal."""
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title, show_header=True, header_style="bold")
    table.add_column("figure")
    table.add_column("value", justify="right")
    for k, v in rows:
        table.add_row(k, v)
    console = Console(file=sys.stdout, width=110, force_terminal=False)
    with console.capture() as cap:
        console.print(table)
    return cap.get()
