"""The command line of every service, derived from its config struct.

A service's config (`KnowledgeConfig`, `PerceptionConfig`, ...) states each setting once: its
name (with its unit), type, default and docstring. This module turns those fields into the
`argparse` flags of `python -m services.<name>`, parses them back into the config, and runs the
service (`run_service`). What it owns:

- `field_docs`: the docstring of each field (the string literal after its annotated assignment).
- `add_config_arguments`: one flag per plain field, `snake_case_unit` -> `--snake-case-unit`,
  default from the struct, help = docstring + "(default: X)":
  `bool` -> `--name/--no-name`; `int`/`float`/`str` typed; `T | None` -> type `T`, default
  None; `list[T]` (or `list[T] | None`) -> repeatable (`--name A --name B`, each occurrence one
  item); the struct's default applies when the flag is absent.
- `ServiceCli`: the config type plus what its fields alone do not say: choices, and the
  fields a service maps by hand (tuples, nested structs, a computed default, one flag for two
  fields) as one `ByHand` (the fields, the `add_arguments` hook that adds their flags, the
  `finish` hook that gives their values). One name per flag: no aliases, and no abbreviations
  (`allow_abbrev=False`).
- `run_service`: parse, build the service, `zenoh_helper.serve_until_signalled`; the exit code.
  `ServiceCli.main` makes it a service's `main(argv=None)`; `ServiceCli.parse` parses a command
  line into the config (what the tests call).

The `zenoh: ZenohOptions` field takes the shared flags of `zenoh_helper.add_zenoh_arguments`
(`--mode --connect --listen --config --prefix`), and every service takes `--log-level`.
"""

from __future__ import annotations

import argparse
import ast
import inspect
import textwrap
import types
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from itertools import pairwise
from typing import Any, Generic, TypeVar, Union, get_args, get_origin

import msgspec

from core import zenoh_helper as zh

C = TypeVar("C", bound=msgspec.Struct)

SCALAR_TYPES: tuple[type[Any], ...] = (int, float, str)
"""Field types that become a typed flag; `bool` is a `--name/--no-name` pair."""

ParserHook = Callable[[argparse.ArgumentParser], None]
"""Adds the flags of the fields a service maps by hand."""
FinishHook = Callable[[argparse.Namespace, argparse.ArgumentParser], Mapping[str, Any]]
"""Config values of the by-hand fields (and replacements of derived ones) from the parsed flags;
it may call `parser.error` (exit code 2)."""


# --------------------------------------------------------------------------- the fields


@cache
def field_docs(config_type: type[msgspec.Struct]) -> dict[str, str]:
    """Each field's docstring, on one line, by field name (base classes first, then overrides)."""
    docs: dict[str, str] = {}
    for klass in reversed(config_type.__mro__):
        if issubclass(klass, msgspec.Struct) and klass is not msgspec.Struct:
            docs.update(_class_field_docs(klass))
    return docs


def _class_field_docs(klass: type[Any]) -> dict[str, str]:
    """The string literals that follow the annotated assignments of one class body."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(klass)))
    body = next(node for node in tree.body if isinstance(node, ast.ClassDef)).body
    docs: dict[str, str] = {}
    for statement, following in pairwise(body):
        if not (isinstance(statement, ast.AnnAssign) and isinstance(statement.target, ast.Name)):
            continue
        if isinstance(following, ast.Expr) and isinstance(following.value, ast.Constant):
            doc = following.value.value
            if isinstance(doc, str):
                docs[statement.target.id] = " ".join(doc.split())
    return docs


def flag_name(field_name: str) -> str:
    """The flag of a field: `detect_timeout_s` -> `--detect-timeout-s` (units kept)."""
    return "--" + field_name.replace("_", "-")


def default_of(info: msgspec.structs.FieldInfo) -> Any:
    """The field's default (a fresh one from its factory); `msgspec.NODEFAULT` if required."""
    if info.default_factory is not msgspec.NODEFAULT:
        return info.default_factory()
    return info.default


def _without_none(annotation: Any) -> tuple[Any, bool]:
    """`T | None` -> (T, True); any other type -> (itself, False)."""
    if get_origin(annotation) in (Union, types.UnionType):
        members = [a for a in get_args(annotation) if a is not type(None)]
        if len(members) == 1 and len(get_args(annotation)) == 2:
            return members[0], True
    return annotation, False


def _list_item(annotation: Any) -> Any | None:
    """`list[T]` with a scalar `T` -> T; None for anything else."""
    if get_origin(annotation) is list:
        (item,) = get_args(annotation) or (None,)
        return item if item in SCALAR_TYPES else None
    return None


def _shown(value: Any) -> str:
    """A default as the help states it."""
    if isinstance(value, list):
        return ", ".join(str(v) for v in value) if value else "none"
    return str(value)


def _help(doc: str, default: Any) -> str:
    """Docstring plus "(default: X)", escaped for argparse's %-formatting."""
    text = doc if default is msgspec.NODEFAULT else f"{doc} (default: {_shown(default)})"
    return text.strip().replace("%", "%%")


# --------------------------------------------------------------------------- the parser


def derived_fields(
    config_type: type[msgspec.Struct], by_hand: Sequence[str] = ()
) -> list[msgspec.structs.FieldInfo]:
    """The fields that get a flag of their own: all but `zenoh` options and the by-hand ones."""
    return [
        info
        for info in msgspec.structs.fields(config_type)
        if info.type is not zh.ZenohOptions and info.name not in by_hand
    ]


def add_config_arguments(
    parser: argparse.ArgumentParser,
    config_type: type[msgspec.Struct],
    *,
    choices: Mapping[str, Sequence[str]] | None = None,
    by_hand: Sequence[str] = (),
) -> None:
    """One flag per field of `config_type` (see the module docstring), `dest` the field's name.

    A field of a type with no flag form (a tuple, a nested struct) must be in `by_hand`;
    otherwise it is a `TypeError` naming the field.
    """
    choices = choices or {}
    docs = field_docs(config_type)
    for info in derived_fields(config_type, by_hand):
        names = [flag_name(info.name)]
        default = default_of(info)
        kwargs = _argument_kwargs(config_type, info, default)
        if info.name in choices:
            kwargs["choices"] = list(choices[info.name])
        action = parser.add_argument(*names, dest=info.name, **kwargs)
        # Set after construction: BooleanOptionalAction would append its own default text.
        action.help = _help(docs.get(info.name, ""), default)


def _argument_kwargs(
    config_type: type[msgspec.Struct], info: msgspec.structs.FieldInfo, default: Any
) -> dict[str, Any]:
    """`add_argument` keywords of one field by its type."""
    annotation, optional = _without_none(info.type)
    required = default is msgspec.NODEFAULT
    if annotation is bool and not optional:
        return {"action": argparse.BooleanOptionalAction, "default": default, "required": required}
    if annotation in SCALAR_TYPES:
        return {"type": annotation, "default": None if required else default, "required": required}
    item = _list_item(annotation)
    if item is not None:
        # Absent: None, and the struct's default applies (argparse would append to a default).
        return {"action": "append", "type": item, "default": None, "required": required}
    raise TypeError(
        f"{config_type.__name__}.{info.name}: no flag for {info.type!r}; map it by hand"
    )


def config_values(
    config_type: type[msgspec.Struct], ns: argparse.Namespace, by_hand: Sequence[str] = ()
) -> dict[str, Any]:
    """Config keywords from parsed flags: the Zenoh options and every derived field's value
    (a repeatable flag that was not given is left out, so that the struct's default applies)."""
    values: dict[str, Any] = {}
    for info in msgspec.structs.fields(config_type):
        if info.type is zh.ZenohOptions:
            values[info.name] = zh.options_from_args(ns)
        elif info.name not in by_hand:
            value = getattr(ns, info.name)
            if value is not None or _list_item(_without_none(info.type)[0]) is None:
                values[info.name] = value
    return values


# --------------------------------------------------------------------------- a service's CLI


@dataclass(frozen=True)
class ByHand:
    """What a service's fields alone do not say: fields with no derived flag (a tuple, a
    computed default, one flag for two fields), the flags `add_arguments` adds for them, and
    `finish`, which turns the parsed flags into those fields' values (it may also check or
    resolve a derived field's value, e.g. a file name)."""

    fields: Sequence[str]
    finish: FinishHook
    add_arguments: ParserHook | None = None


@dataclass(frozen=True)
class ServiceCli(Generic[C]):
    """A service's command line: its config type plus what the fields alone do not say."""

    config_type: type[C]
    prog: str
    """`python -m services.<name>`."""
    description: str | None = None
    choices: Mapping[str, Sequence[str]] = field(default_factory=dict)
    """The values a `str` field's flag accepts, by field."""
    by_hand: ByHand | None = None
    """The fields the service maps by hand, with their flags and values."""

    def __post_init__(self) -> None:
        known = set(self.config_type.__struct_fields__)
        for what, names in (
            ("choices", self.choices),
            ("by_hand", self.by_hand.fields if self.by_hand else ()),
        ):
            unknown = sorted(set(names) - known)
            if unknown:
                raise ValueError(f"{what}: no field {unknown} in {self.config_type.__name__}")

    @property
    def _hand_fields(self) -> Sequence[str]:
        return self.by_hand.fields if self.by_hand is not None else ()

    def parser(self) -> argparse.ArgumentParser:
        """Zenoh flags, one flag per field, the by-hand flags, `--log-level`."""
        parser = argparse.ArgumentParser(
            prog=self.prog, description=self.description, allow_abbrev=False
        )
        zh.add_zenoh_arguments(parser)
        add_config_arguments(
            parser,
            self.config_type,
            choices=self.choices,
            by_hand=self._hand_fields,
        )
        if self.by_hand is not None and self.by_hand.add_arguments is not None:
            self.by_hand.add_arguments(parser)
        parser.add_argument("--log-level", default="INFO", help="logging level (default: INFO)")
        return parser

    def parse(self, argv: Sequence[str] | None = None) -> C:
        """Parse `argv` (None: `sys.argv`), configure logging, and build the config."""
        parser = self.parser()
        ns = parser.parse_args(argv)
        zh.configure_logging(ns.log_level)
        values = config_values(self.config_type, ns, self._hand_fields)
        if self.by_hand is not None:
            values.update(self.by_hand.finish(ns, parser))
        return self.config_type(**values)

    def main(self, service_factory: Callable[[C], zh.Service], *, name: str) -> ServiceMain[C]:
        """The `main(argv=None)` of a service's `__main__`: `run_service` with this command
        line, the service built by `service_factory`."""
        return ServiceMain(self, service_factory, name)


@dataclass(frozen=True)
class ServiceMain(Generic[C]):
    """`main(argv=None) -> int` of a service (`ServiceCli.main`): see `run_service`."""

    cli: ServiceCli[C]
    service_factory: Callable[[C], zh.Service]
    name: str
    """The service's name in the log."""

    def __call__(self, argv: Sequence[str] | None = None) -> int:
        return run_service(self.cli, self.service_factory, argv, name=self.name)


def run_service(
    cli: ServiceCli[C],
    service_factory: Callable[[C], zh.Service],
    argv: Sequence[str] | None = None,
    *,
    name: str,
) -> int:
    """`main()` of a service: parse the flags, build the service, serve until signalled."""
    config = cli.parse(argv)
    return zh.serve_until_signalled(service_factory(config), name)
