"""The schema of a sweep file: what every run starts from, and how runs differ.

A sweep names one or more *bases* (a scenario file, or one run of a comparison file:
variant, condition and task) and either

- `!Grid {axes: [...]}`: every combination of the axes' values, one run each (a gain
  grid K_q × D_q, or K_p × estimator), or
- `!RandomCollisions {count: N, seed: S, ...}`: N seeded random collisions, each on a
  link of the arm at a point of its surface, with a random direction, magnitude,
  duration and start, a random payload the controller does not know, and random seeds
  for the mass perturbation and the noise. Run k uses base k mod len(bases) and the seed
  `seed + k`, and is reproduced from that seed alone.

Loaded with Drake's `yaml_load_typed` (unknown keys are errors, named with their line, see
`experiments.yaml_input`), then `validate()`.
"""

# No `from __future__ import annotations`: yaml_load_typed reads real annotation types.
import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Union

from nsimp_drake.experiments.yaml_input import YamlLocations, load_typed, read_text_file
from nsimp_drake.validation import (
    FieldError,
    check_choice,
    check_integer,
    check_number,
    check_vector,
    field_path,
)

__all__ = ["Grid", "GridAxis", "RandomCollisions", "SweepBase", "SweepConfig", "load_sweep"]

TASKS = ("tracking", "collision", "push")


@dataclass
class SweepBase:
    """The scenario the runs of a sweep start from: a scenario file, or one comparison run."""

    # A scenario file, relative to the sweep file; leave empty to name a comparison run.
    scenario: str = ""
    # A comparison file, relative to the sweep file, with the variant, condition and task below.
    comparison: str = ""
    # The comparison's variant (its `name`), e.g. nsimp.
    variant: str = ""
    # The comparison's plant condition (its `name`), e.g. realistic.
    condition: str = ""
    # The comparison's task: tracking, collision or push.
    task: str = "collision"
    # Simulated time of each run [s]; 0 keeps the base's own duration.
    duration_s: float = 0.0
    # Short label of this base in tables and plots; by default the file's stem.
    label: str = ""

    def validate(self, path: str) -> None:
        """Raises FieldError naming the field."""
        if bool(self.scenario) == bool(self.comparison):
            raise FieldError(path, "exactly one of `scenario` or `comparison`",
                             {"scenario": self.scenario, "comparison": self.comparison})
        if self.comparison:
            for name in ("variant", "condition"):
                if not getattr(self, name):
                    raise FieldError(field_path(path, name), "the name of one in the comparison",
                                     getattr(self, name))
            check_choice(field_path(path, "task"), self.task, TASKS)
        check_number(field_path(path, "duration_s"), self.duration_s, 0.0, unit="s")


@dataclass
class GridAxis:
    """One axis of a grid: a scenario field and the values it takes."""

    # The field, by its YAML path in the scenario, e.g. controller.gains.K_q.
    field: str = ""
    # Its numeric values (a list field such as a gain diagonal gets [value]) ...
    values: list[float] = dataclasses.field(default_factory=list)
    # ... or its text values (e.g. estimators); give exactly one of the two lists.
    words: list[str] = dataclasses.field(default_factory=list)

    def validate(self, path: str) -> None:
        """Raises FieldError naming the field."""
        if not self.field:
            raise FieldError(field_path(path, "field"), "a scenario field's YAML path", self.field)
        if bool(self.values) == bool(self.words):
            raise FieldError(path, "exactly one non-empty list of `values` or `words`",
                             {"values": self.values, "words": self.words})
        if self.values:
            check_vector(field_path(path, "values"), self.values, None)

    def levels(self) -> list:
        """The axis' values, numbers or words."""
        return list(self.values) if self.values else list(self.words)


@dataclass
class Grid:
    """Every combination of the axes' values, one run each (for each base)."""

    # The axes; the first varies slowest.
    axes: list[GridAxis] = field(default_factory=list)

    def validate(self, path: str) -> None:
        """Raises FieldError naming the field."""
        if not self.axes:
            raise FieldError(field_path(path, "axes"), "a list of at least one axis", self.axes)
        for i, axis in enumerate(self.axes):
            axis.validate(field_path(field_path(path, "axes"), i))
        names = [axis.field for axis in self.axes]
        if len(set(names)) != len(names):
            raise FieldError(field_path(path, "axes"), "axes on distinct fields", names)


@dataclass
class RandomCollisions:
    """N seeded random collisions (each from its own seed; see the module docstring)."""

    # Number of runs.
    count: int = 100
    # Seed of run 0; run k uses seed + k.
    seed: int = 0
    # Links that can be hit, by body name; empty means every moving link with visual geometry.
    bodies: list[str] = field(default_factory=list)
    # Range of the force's magnitude [N].
    force_N: list[float] = field(default_factory=lambda: [50.0, 150.0])
    # Range of the force's duration [s].
    duration_s: list[float] = field(default_factory=lambda: [0.02, 0.2])
    # Range of the collision's start time [s].
    start_s: list[float] = field(default_factory=lambda: [1.5, 3.0])
    # Largest angle between the force and the inward normal of the surface at the point [deg].
    cone_deg: float = 30.0
    # Range of the payload's mass [kg], unknown to the controller.
    payload_kg: list[float] = field(default_factory=lambda: [0.0, 2.0])
    # Draw a seed for the mass perturbation and the noise of each run (when the base has them on).
    draw_plant_seeds: bool = True

    def validate(self, path: str) -> None:
        """Raises FieldError naming the field."""
        check_integer(field_path(path, "count"), self.count, 1)
        check_integer(field_path(path, "seed"), self.seed, 0, 2**31, high_open=True)
        for name, unit, low in (("force_N", "N", 0.0), ("duration_s", "s", 0.0),
                                ("start_s", "s", 0.0), ("payload_kg", "kg", 0.0)):
            values = check_vector(field_path(path, name), getattr(self, name), 2, low, unit=unit)
            if values[0] > values[1]:
                raise FieldError(field_path(path, name), "a range [low, high] with low <= high",
                                 getattr(self, name))
        check_number(field_path(path, "cone_deg"), self.cone_deg, 0.0, 80.0, unit="deg")


@dataclass
class SweepConfig:
    """A sweep: bases, how the runs differ, and how they are batched."""

    # Title of tables and plots, and the stem of run ids.
    name: str = "sweep"
    # What the runs start from; random runs cycle through them.
    bases: list[SweepBase] = field(default_factory=list)
    # How the runs differ.
    runs: Union[Grid, RandomCollisions] = field(default_factory=Grid)
    # Runs per task sent to a worker (spreads its start-up cost).
    batch_size: int = 4
    # Worker processes of the default local cluster (0 runs in this process).
    workers: int = 2

    def validate(self) -> None:
        """Raises FieldError naming the field."""
        if not self.bases:
            raise FieldError("bases", "a list of at least one base", self.bases)
        for i, base in enumerate(self.bases):
            base.validate(field_path("bases", i))
        check_integer("batch_size", self.batch_size, 1)
        check_integer("workers", self.workers, 0)
        self.runs.validate("runs")


def load_sweep(path: str | Path) -> SweepConfig:
    """Reads a sweep file (unknown keys are an error) and validates it; FieldError naming the
    file, line and field otherwise."""
    locations = YamlLocations(str(path))
    config = load_typed(SweepConfig, read_text_file(path, "sweep"), str(path), locations=locations)
    with locations.blaming():
        config.validate()
    return config
