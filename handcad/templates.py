"""The one loader for data files under ``templates/`` (profiles, anatomy, materials, hardware).

The folder is found next to the package (a checkout or an editable install);
``HANDCAD_TEMPLATES`` points elsewhere.
"""
from __future__ import annotations

import os
import tomllib
from functools import lru_cache
from pathlib import Path

from handcad.errors import InputError


def templates_dir() -> Path:
    env = os.environ.get("HANDCAD_TEMPLATES")
    return Path(env) if env else Path(__file__).resolve().parent.parent / "templates"


def read_toml(path: Path) -> dict:
    """Parse a TOML file; a malformed one is an :class:`InputError` naming the file and line."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file", str(path), "no such file") from None
    if not text.strip():
        raise InputError("file", str(path), "the file is empty")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError("file", str(path), f"malformed TOML ({err})") from None


@lru_cache(maxsize=None)
def load(name: str) -> dict:
    """``load("anatomy")`` reads ``templates/anatomy.toml`` (cached)."""
    return read_toml(templates_dir() / f"{name}.toml")


def material(name: str) -> dict:
    """One material of templates/materials.toml, with its name; an unknown one is an InputError."""
    data = load("materials")
    if name not in data:
        raise InputError("material", name, f"unknown material; known: {', '.join(sorted(data))}")
    return {"name": name, **data[name]}
