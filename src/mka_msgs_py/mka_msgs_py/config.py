"""Locating the cell's YAML files: explicit path, ament share, or the source tree."""
from __future__ import annotations

import os
from pathlib import Path

import yaml

PACKAGE = "mka_msgs_py"
_SOURCE_CONFIG = Path(__file__).resolve().parents[3] / "config"


def config_dir() -> Path:
    """The folder holding the cell's YAML files.

    ``$MKA_CONFIG_DIR`` wins; then ``share/mka_msgs_py/config`` of an installed
    workspace (ament index); then ``config/`` of the source checkout.
    """
    override = os.environ.get("MKA_CONFIG_DIR")
    if override:
        return Path(override)
    try:
        from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
        try:
            share = Path(get_package_share_directory(PACKAGE)) / "config"
            if share.is_dir():
                return share
        except PackageNotFoundError:
            pass
    except ImportError:
        pass
    return _SOURCE_CONFIG


def resolve_config(name_or_path: str) -> Path:
    """An existing path as given, or ``name`` inside :func:`config_dir`; raises if absent."""
    path = Path(name_or_path).expanduser()
    if path.is_file():
        return path
    candidate = config_dir() / name_or_path
    if candidate.is_file():
        return candidate
    raise FileNotFoundError(f"config file {name_or_path!r} not found (looked at {path} "
                            f"and {candidate})")


def load_yaml(name_or_path: str) -> dict:
    """Load a YAML mapping, with the file named in any parse error."""
    path = resolve_config(name_or_path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ValueError(f"{path} is not valid YAML: {error}") from error
    if not isinstance(data, dict):
        raise ValueError(f"{path} must hold a YAML mapping, got {type(data).__name__}")
    return data
