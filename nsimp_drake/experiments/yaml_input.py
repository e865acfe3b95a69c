"""Typed YAML input whose refusals name the file, the line and column, and the YAML path.

Drake's `yaml_load_typed` does the loading, but its errors name at most the last key
("could not convert string to float: 'abc'") or nothing at all. So the text is first
checked here against the same schema, with the same conversion rules, on PyYAML's node
tree, which keeps the line and column of every value. The first problem is raised as a
`FieldError` located at `file:line:column`, e.g.

    diagrams/x.yaml:4:15: controller.estimator must be a string, got False (...)

The check also records where every YAML path was written (`YamlLocations`), so that a
value refused later (a range check, a singular q0) is blamed on the file or on `--set`,
whichever wrote it, with its line.
"""

from __future__ import annotations

import collections.abc
import dataclasses
import types
import typing
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import yaml
from pydrake.common import pretty_class_name
from pydrake.common.yaml import yaml_load_typed

from nsimp_drake.validation import FieldError, InputError, Verbatim, field_path

__all__ = ["YamlLocations", "load_typed", "read_text_file"]

_STANDARD_TAG = "tag:yaml.org,2002:"
_KINDS = {bool: "true or false", int: "an integer", float: "a number", str: "a string",
          bytes: "binary data", Path: "a path (a string)"}
_BOOLEAN_WORDS = "YAML 1.1 reads yes, no, on, off, true and false unquoted as booleans: quote it"


def read_text_file(path: str | Path, argument: str) -> str:
    """The text of the YAML file `path`, given as `argument`; FieldError if it cannot be read."""
    path = Path(path)
    allowed = "a readable YAML file"
    if path.is_dir():
        raise FieldError(argument, allowed, str(path), "a directory")
    try:
        return path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise FieldError(argument, allowed, str(path), "no such file") from None
    except UnicodeDecodeError as error:
        raise FieldError(argument, allowed, str(path),
                         f"not UTF-8 text: byte {error.object[error.start]:#04x} at offset "
                         f"{error.start}") from None
    except OSError as error:
        raise FieldError(argument, allowed, str(path), error.strerror or str(error)) from None


class YamlLocations:
    """Where each YAML path of the loaded documents was written, to blame refusals on it.

    Documents are added in load order (the file, then `--set`); a later one overrides.
    """

    def __init__(self, default: str):
        self.default = default  # blamed when no document wrote the path (a default value)
        self._documents: list[dict[str, tuple[str, bool]]] = []

    def add_document(self) -> dict[str, tuple[str, bool]]:
        """A new, empty map {path: (location, replaces_children)} for the next document."""
        self._documents.append({})
        return self._documents[-1]

    def locate(self, path: str) -> str | None:
        """`file:line:column` (or `--set:…`) that wrote `path` or what holds it, else the default;
        None for a command-line option (`--duration`), which names itself.

        A mapping written without a tag merges into the defaults, so it does not claim the
        fields under it; a scalar, a list or a tagged mapping replaces them, so it does.
        """
        if path.startswith("--"):
            return None
        prefixes = _prefixes(path)
        for document in reversed(self._documents):
            if path in document:
                return document[path][0]
            for prefix in prefixes:
                if prefix in document and document[prefix][1]:
                    return document[prefix][0]
        return self.default

    @contextmanager
    def blaming(self) -> Iterator[None]:
        """Re-raises any InputError raised inside as written where its path was written."""
        try:
            yield
        except FieldError as error:
            raise error.located(self.locate(error.path)) from error
        except InputError as error:
            raise error.located(self.default) from error


def _prefixes(path: str) -> list[str]:
    """`a.b[2].c` → [`a.b[2]`, `a.b`, `a`]: longest first."""
    cuts = [i for i, c in enumerate(path) if c in ".["]
    return [path[:i] for i in reversed(cuts) if i > 0]


def load_typed(schema, text: str, source: str, *, defaults=None,
               locations: YamlLocations | None = None):
    """Loads YAML `text` (from `source`: a file name or `--set`) as `schema`, over `defaults`.

    Raises InputError for a YAML syntax error and FieldError for a value the schema cannot
    hold (an unknown key, a wrong type, a missing tag), each located at its line and column.
    """
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.MarkedYAMLError as error:
        raise InputError(_syntax_message(error), _where(source, error.problem_mark)) from None
    except yaml.YAMLError as error:
        raise InputError(f"YAML syntax error: {error}", source) from None
    record = locations.add_document() if locations is not None else {}
    if root is None:
        raise FieldError("the document", _describe(schema), Verbatim("nothing"),
                         "an empty document", source)
    _Checker(source, record).check(root, schema, "", top=True)
    try:
        return yaml_load_typed(schema=schema, data=text, defaults=defaults)
    except Exception as error:  # a rule this check does not know: still one line
        first_line = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        raise InputError(f"cannot be read as {pretty_class_name(schema)}: {first_line}",
                         source) from error


def _where(source: str, mark) -> str:
    return f"{source}:{mark.line + 1}:{mark.column + 1}" if mark is not None else source


def _syntax_message(error: yaml.MarkedYAMLError) -> str:
    text = f"YAML syntax error: {error.problem}"
    if error.context and error.context_mark is not None:
        mark = error.context_mark
        text += f" ({error.context}, at line {mark.line + 1}, column {mark.column + 1})"
    return text


def _field_types(schema) -> dict[str, typing.Any] | None:
    if dataclasses.is_dataclass(schema):
        return {f.name: f.type for f in dataclasses.fields(schema)}
    fields = getattr(schema, "__fields__", None)  # Drake's DefAttributesUsingSerialize
    return None if fields is None else {f.name: f.type for f in fields}


def _is_union(schema) -> bool:
    return typing.get_origin(schema) in (typing.Union, types.UnionType)


def _describe(schema) -> str:
    """What a schema type accepts, in words."""
    if schema in _KINDS:
        return _KINDS[schema]
    if schema is np.ndarray:
        return "a list of numbers"
    origin, args = typing.get_origin(schema), typing.get_args(schema)
    if origin is list:
        return f"a list of {_plural(args[0])}"
    if origin in (dict, collections.abc.Mapping):
        return f"a mapping of names to {_plural(args[1])}"
    if _is_union(schema):
        options = [a for a in args if a is not type(None)]
        text = "one of " + ", ".join(f"!{pretty_class_name(a)} {{...}}" for a in options)
        return text + " (or null)" if len(options) < len(args) else text
    fields = _field_types(schema) or {}
    return f"a mapping of {pretty_class_name(schema)} fields ({', '.join(fields)})"


def _plural(schema) -> str:
    words = {bool: "true/false values", int: "integers", float: "numbers", str: "strings"}
    return words.get(schema, f"items, each {_describe(schema)}")


def _got(node) -> Verbatim:
    """The value of a node as written: `abc`, `'abc'`, `a list`, `a mapping`."""
    if isinstance(node, yaml.SequenceNode):
        return Verbatim("a list")
    if isinstance(node, yaml.MappingNode):
        return Verbatim("a mapping")
    if node.style in ("'", '"'):
        return Verbatim(repr(node.value))
    return Verbatim(node.value if node.value else "null")


class _Checker:
    """Walks a YAML node tree beside a schema type, as Drake's loader would read it."""

    def __init__(self, source: str, record: dict[str, tuple[str, bool]]):
        self.source = source
        self.record = record
        self._constructor = yaml.SafeLoader("")

    def refuse(self, node, path: str, allowed: str, value, note: str = "") -> typing.NoReturn:
        raise FieldError(path or "the document", allowed, value, note,
                         _where(self.source, node.start_mark))

    def check(self, node, schema, path: str, top: bool = False) -> None:
        tagged = not node.tag.startswith(_STANDARD_TAG)
        replaces = not isinstance(node, yaml.MappingNode) or tagged
        if path:
            self.record[path] = (_where(self.source, node.start_mark), replaces)
        optional = [a for a in typing.get_args(schema) if a is not type(None)]
        if _is_union(schema) and len(optional) == 1:  # Optional[T]
            if node.tag == _STANDARD_TAG + "null":
                return
            schema = optional[0]
        if _is_union(schema):
            return self._check_union(node, schema, path)
        origin, args = typing.get_origin(schema), typing.get_args(schema)
        is_list = schema is np.ndarray or origin is list
        if is_list and not isinstance(node, yaml.SequenceNode):
            self.refuse(node, path, _describe(schema), _got(node),
                        f"tagged {node.tag}: a list of one is [{node.tag} {{...}}]" if tagged else "")
        if tagged:
            self.refuse(node, path, _describe(schema) + " with no tag", Verbatim(node.tag),
                        "a tag only chooses among the options of a field that has them")
        if schema in _KINDS:
            return self._check_scalar(node, schema, path)
        if is_list:
            item = float if schema is np.ndarray else args[0]
            for i, child in enumerate(node.value):
                self.check(child, item, field_path(path, i))
            return
        if origin in (dict, collections.abc.Mapping):
            for key, child in self._pairs(node, schema, path):
                self.check(child, args[1], field_path(path, key))
            return
        fields = _field_types(schema)
        if fields is None:
            return  # a type Drake's loader handles on its own terms
        for key, child in self._pairs(node, schema, path):
            if top and key.startswith("_"):
                continue  # Drake drops private root keys (anchors and templates)
            if key not in fields:
                self.refuse(self._key_node(node, key), field_path(path, key),
                            "one of the fields " + ", ".join(fields), key, "unknown field")
            self.check(child, fields[key], field_path(path, key))

    def _check_union(self, node, schema, path: str) -> None:
        options = [a for a in typing.get_args(schema) if a is not type(None)]
        if not isinstance(node, yaml.MappingNode):
            self.refuse(node, path, _describe(schema), _got(node))
        if node.tag.startswith(_STANDARD_TAG):
            chosen = options[0]  # no tag: the first option, as Drake does
        else:
            names = {pretty_class_name(a).split("[", 1)[0]: a for a in options}
            chosen = names.get(node.tag[1:])
            if chosen is None:
                self.refuse(node, path, _describe(schema), Verbatim(node.tag), "unknown tag")
        self.check(yaml.MappingNode(_STANDARD_TAG + "map", node.value, node.start_mark,
                                    node.end_mark), chosen, path)
        self.record[path] = (_where(self.source, node.start_mark), True)

    def _key_node(self, node, key: str):
        return next(k for k, _ in node.value if k.value == key)

    def _pairs(self, node, schema, path: str) -> list[tuple[str, typing.Any]]:
        if not isinstance(node, yaml.MappingNode):
            self.refuse(node, path, _describe(schema), _got(node))
        seen: dict[str, int] = {}
        for key, _ in node.value:
            if key.tag == _STANDARD_TAG + "merge":
                continue
            if not isinstance(key, yaml.ScalarNode) or key.tag != _STANDARD_TAG + "str":
                self.refuse(key, path, "a mapping with names (strings) as keys", _got(key))
            if key.value in seen:
                self.refuse(key, field_path(path, key.value), "given once", Verbatim("it twice"),
                            f"lines {seen[key.value]} and {key.start_mark.line + 1}")
            seen[key.value] = key.start_mark.line + 1
        self._constructor.flatten_mapping(node)  # resolves `<<: *anchor` merge keys
        return [(key.value, value) for key, value in node.value]

    def _check_scalar(self, node, schema, path: str) -> None:
        allowed = _KINDS[schema]
        if not isinstance(node, yaml.ScalarNode):
            self.refuse(node, path, allowed, _got(node))
        value = self._constructor.construct_object(node)
        if type(value) is schema or (schema is Path and isinstance(value, str)):
            return
        if schema is float and type(value) is int:
            return
        if schema is int and type(value) is float and value.is_integer():
            return
        if schema in (float, int) and isinstance(value, str):
            try:
                schema(value)
                return
            except ValueError:
                pass
        if schema is bool and value in ("true", "false"):
            return
        note = ""
        if schema is str and isinstance(value, bool):
            note = _BOOLEAN_WORDS + f", '{node.value}'"
        elif schema is str:
            note = f"quote it to make it a string, '{node.value}'"
        self.refuse(node, path, allowed, _got(node), note)
