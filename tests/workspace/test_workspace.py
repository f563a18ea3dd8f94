"""The workspace is a real colcon/ament workspace, and every package keeps the layering rule."""
from __future__ import annotations

import ast
import configparser
import re
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("mka_msgs_py", "mka_perception", "mka_grasp", "mka_ur5_inspire")
NODE_MODULE = re.compile(r"(_node|cell)\.py$")
RCLPY_ADAPTERS = {"node_tools.py"}


def _console_scripts(package: str) -> list[tuple[str, str]]:
    tree = ast.parse((REPO / "src" / package / "setup.py").read_text())
    scripts = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Constant) and isinstance(node.value, str) and " = " in node.value:
            name, target = (part.strip() for part in node.value.split("=", 1))
            if ":" in target:
                scripts.append((name, target))
    return scripts


@pytest.mark.parametrize("package", PACKAGES)
def test_package_xml_parses_as_format_3_ament_python(package):
    manifest = parse_package(str(REPO / "src" / package / "package.xml"))
    assert manifest.name == package and manifest.package_format == 3
    assert manifest.get_build_type() == "ament_python"
    deps = {dep.name for dep in manifest.exec_depends}
    assert "rclpy" in deps
    if package != "mka_msgs_py":
        assert "mka_msgs_py" in deps


@pytest.mark.parametrize("package", PACKAGES)
def test_setup_cfg_installs_scripts_where_ros2_run_looks(package):
    config = configparser.ConfigParser()
    config.read(REPO / "src" / package / "setup.cfg")
    assert config["develop"]["script_dir"] == f"$base/lib/{package}"
    assert config["install"]["install_scripts"] == f"$base/lib/{package}"
    assert (REPO / "src" / package / "resource" / package).is_file()


@pytest.mark.parametrize("package", PACKAGES)
def test_colcon_install_has_executables_and_ament_index(package):
    install = REPO / "install" / package
    assert (install / "share" / "ament_index" / "resource_index" / "packages" / package).exists()
    assert (install / "share" / package / "package.xml").exists()
    for name, _ in _console_scripts(package):
        assert (install / "lib" / package / name).is_file(), f"{package}/{name} not installed"


def test_config_is_installed_with_mka_msgs_py():
    installed = REPO / "install" / "mka_msgs_py" / "share" / "mka_msgs_py" / "config"
    for yaml_file in (REPO / "config").glob("*.yaml"):
        assert (installed / yaml_file.name).exists(), f"{yaml_file.name} not installed"


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package", PACKAGES)
def test_core_modules_never_import_rclpy(package):
    offenders = [str(path.relative_to(REPO))
                 for path in (REPO / "src" / package / package).rglob("*.py")
                 if not NODE_MODULE.search(path.name) and path.name not in RCLPY_ADAPTERS
                 and "ros" not in path.parts and "rclpy" in _imports(path)]
    assert not offenders, f"core modules importing rclpy: {offenders}"
