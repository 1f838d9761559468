"""Reading the TOML files stsbio's users write (scenarios, studies), with clear errors."""
from __future__ import annotations

from pathlib import Path
from typing import Union

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

__all__ = ["read_toml", "loads_toml", "tomllib"]

loads_toml = tomllib.loads


def read_toml(path: Union[str, Path], error: type, what: str) -> dict:
    """The table in ``path``; a missing file is FileNotFoundError("<path>: no such <what>
    file"), bad TOML is ``error("<path>: not valid TOML: ...")``."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such {what} file") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise error(f"{path}: not valid TOML: {err}") from None
