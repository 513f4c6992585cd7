"""Write the built-in car-door path into examples/car_door/ (CSV and RAPID module).

    python examples/regenerate.py

tests/test_examples.py fails when the committed files differ from what this writes.
"""

from __future__ import annotations

from pathlib import Path

from rapidgen.fileio import atomic_write_files
from rapidgen.paths.cardoor import car_door_path
from rapidgen.paths.csvfile import path_to_csv
from rapidgen.sim.demo import PATH_MODULE, path_module_text

HERE = Path(__file__).resolve().parent


def expected_files() -> dict[Path, str]:
    """File -> text of every generated example file."""
    return {
        HERE / "car_door" / "car_door_path.csv": path_to_csv(car_door_path()),
        HERE / "car_door" / f"{PATH_MODULE}.mod": path_module_text(),
    }


if __name__ == "__main__":
    files = expected_files()
    atomic_write_files(dict(files))
    for f in files:
        print(f)
