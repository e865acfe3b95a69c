"""Prints the bad-input table: each case of tests/test_bad_inputs.py, its exit code and line.

    python tests/print_bad_input_table.py > bad_inputs.md

Each case runs as the test runs it, in a temporary folder whose path is shown as `.../`.
"""

import contextlib
import io
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import pytest
import test_bad_inputs as cases


def main() -> None:
    print("| case | exit code | message (stderr) |")
    print("|---|---|---|")
    for case in cases.CASES:
        with tempfile.TemporaryDirectory() as tmp, pytest.MonkeyPatch.context() as patch:
            if case.setup == "disk_full":
                patch.setattr(cases.RunLog, "save_npz", cases.full_disk_save)
            folder = Path(tmp) / "case"
            folder.mkdir()
            err = io.StringIO()
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                code = cases.run_case(case, folder)
            line = err.getvalue().strip().replace(str(folder) + "/", ".../").replace(str(folder), "...")
        cell = line.replace("|", "\\|")
        print(f"| {case.id} | {code} | `{cell}` |")


if __name__ == "__main__":
    main()
