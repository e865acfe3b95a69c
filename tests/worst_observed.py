"""The worst values a test module observed, printed when the module's tests end (visible with
`pytest -s`): the margins the tests had, beside the bounds they assert."""

from __future__ import annotations

import pytest


class WorstObserved(dict):
    """{what: value}; `largest` keeps the largest value seen under each name, and
    `printing_fixture()` is the module-scoped autouse fixture that prints them all at the end.

    `heading` is printed first; each line then shows a name padded to `width` and its value
    in `number_format`.
    """

    def __init__(self, heading: str, width: int, number_format: str):
        super().__init__()
        self.heading, self.width, self.number_format = heading, width, number_format

    def largest(self, what: str, value: float) -> None:
        """Keeps `value` under `what` if it is the largest seen so far."""
        self[what] = max(self.get(what, -float("inf")), float(value))

    def printing_fixture(self):
        """A fixture to assign to a module-level name (pytest then uses it for that module)."""
        @pytest.fixture(scope="module", autouse=True)
        def print_worst_observed():
            yield
            print(f"\n{self.heading}")
            for what, value in sorted(self.items()):
                print(f"  {what:{self.width}s} {value:10{self.number_format}}")
        return print_worst_observed
