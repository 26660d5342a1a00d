"""The category-to-class mapping file and where world files are found."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Final

import msgspec

from services.pyrobosim.errors import WorldFileError

DEFAULT_MAPPING: Final = Path(__file__).with_name("mapping.toml")
"""`services/pyrobosim/mapping.toml`: the shipped worlds' categories."""


class Containers(msgspec.Struct, forbid_unknown_fields=True):
    categories: list[str] = []
    """Location categories that open and close."""


class Mapping(msgspec.Struct, forbid_unknown_fields=True):
    """PyRoboSim categories to ontology classes."""

    locations: dict[str, str] = {}
    """Location category (`table`) -> class of its object spawns (`Table`)."""
    objects: dict[str, str] = {}
    """Object category (`apple`) -> class (`Apple`)."""
    containers: Containers = msgspec.field(default_factory=Containers)

    def location_class(self, category: str) -> str:
        """The class of a location category; an unmapped one keeps its name."""
        return self.locations.get(category, category)

    def object_class(self, category: str) -> str:
        """The class of an object category; an unmapped one keeps its name."""
        return self.objects.get(category, category)


def load_mapping(path: Path) -> Mapping:
    """Read a mapping TOML (`[locations]`, `[objects]`, `[containers] categories`)."""
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise WorldFileError(f"cannot read mapping file {path}: {exc.strerror}") from exc
    except tomllib.TOMLDecodeError as exc:
        raise WorldFileError(f"mapping file {path} is not valid TOML: {exc}") from exc
    try:
        return msgspec.convert(data, Mapping)
    except msgspec.ValidationError as exc:
        raise WorldFileError(
            f"mapping file {path}: {exc} (tables: [locations], [objects], [containers])"
        ) from exc


def shipped_worlds() -> list[str]:
    """The world YAML files that come with PyRoboSim."""
    from pyrobosim.utils.general import get_data_folder

    return sorted(p.name for p in Path(get_data_folder()).glob("*world*.yaml"))


def world_path(name: str | Path) -> Path:
    """A world file: a path that exists, or a bare name of a world shipped with PyRoboSim
    (`test_world.yaml`, `pddlstream_simple_world`)."""
    path = Path(name)
    if path.is_file():
        return path
    if path.parent == Path("."):
        from pyrobosim.utils.general import get_data_folder

        data = Path(get_data_folder())
        for candidate in (data / path.name, data / f"{path.name}.yaml"):
            if candidate.is_file():
                return candidate
    raise WorldFileError(
        f"no world file {str(name)!r}; give a path or one of PyRoboSim's worlds: "
        + ", ".join(shipped_worlds())
    )
