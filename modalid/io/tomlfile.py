"""TOML lab files (properties, ``campaign.toml``, sweep specs): parsed in one place."""
from __future__ import annotations

import tomllib

from modalid.errors import InputError
from modalid.inputs import input_file


def load_toml(path) -> dict:
    """Parse a TOML file, refusing a missing, non-UTF-8 or invalid file in one line."""
    path = input_file(path, "TOML file")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise InputError("not a UTF-8 text file", file=path) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", file=path) from None
