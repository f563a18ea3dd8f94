"""The workspace is a real colcon/ament workspace, its package edges point one way and are
declared, and every package keeps the layering rule (no rclpy in the core)."""
from __future__ import annotations

import ast
import configparser
import re
import sys
from pathlib import Path

import pytest
from catkin_pkg.package import parse_package

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("mka_msgs_py", "mka_perception", "mka_grasp", "mka_ur5_inspire", "mka_sim",
            "mka_bringup")
# The one allowed dependency graph: mka_msgs_py <- {perception, grasp, ur5_inspire} <- mka_sim
# <- mka_bringup (bringup may also use the middle three directly).
MIDDLE = {"mka_perception", "mka_grasp", "mka_ur5_inspire"}
ALLOWED_EDGES = {
    "mka_msgs_py": set(),
    **{package: {"mka_msgs_py"} for package in MIDDLE},
    "mka_sim": {"mka_msgs_py", *MIDDLE},
    "mka_bringup": {"mka_msgs_py", *MIDDLE, "mka_sim"},
}
# ROS packages imported by name: each import must be an <exec_depend> of the same name.
ROS_PACKAGES = {"rclpy", "std_msgs", "sensor_msgs", "geometry_msgs", "trajectory_msgs",
                "diagnostic_msgs", "visualization_msgs", "std_srvs", "builtin_interfaces",
                "rcl_interfaces",
                "ament_index_python", "launch", "launch_ros", "action_msgs", "control_msgs",
                "rclpy_message_converter", "rosidl_runtime_py", "rcl_interfaces"}
# Third-party modules with a rosdep key: the key must be declared.
ROSDEP_KEYS = {"numpy": "python3-numpy", "yaml": "python3-yaml", "cv2": "python3-opencv",
               "scipy": "python3-scipy", "serial": "python3-serial", "torch": "python3-torch"}
# Third-party modules without a rosdep key: the pip name must be in requirements.in.
PIP_ONLY = {"timm": "timm", "segment_anything": "segment-anything", "rosbags": "rosbags",
            "ruckig": "ruckig", "mujoco": "mujoco", "pymodbus": "pymodbus", "pinocchio": "pin",
            "sklearn": "scikit-learn", "tqdm": "tqdm", "threadpoolctl": "threadpoolctl",
            "setuptools": "setuptools", "example_robot_data": "example-robot-data"}
# Optional modules, imported lazily and only where installed: the real UR's RTDE path (with
# an install hint) and triton (torch's own dependency, loaded before EGL by mka_sim.camera).
OPTIONAL = {"rtde_control", "rtde_receive", "triton"}
NODE_MODULE = re.compile(r"(_node|cell)\.py$")
RCLPY_ADAPTERS = {"node_tools.py"}


def _console_scripts(package: str) -> list[tuple[str, str]]:
    """(name, "module:function") of every console script in the package's setup.py."""
    tree = ast.parse((REPO / "src" / package / "setup.py").read_text())
    scripts = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Dict):
            continue
        for key, value in zip(node.keys, node.values):
            if isinstance(key, ast.Constant) and key.value == "console_scripts":
                for entry in value.elts:
                    name, target = (part.strip() for part in entry.value.split("=", 1))
                    scripts.append((name, target))
    return scripts


def _imports(path: Path) -> set[str]:
    """Top-level names of the absolute imports in ``path`` (wherever they stand)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
    return names


def _exec_depends(package_xml: Path) -> set[str]:
    return {dep.name for dep in parse_package(str(package_xml)).exec_depends}


def _requirements() -> set[str]:
    names = set()
    for line in (REPO / "requirements.in").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            names.add(re.split(r"[\[<>=!~ ]", line)[0].lower())
    return names


def dependency_problems(src: Path, allowed: dict[str, set[str]], requirements: set[str]
                        ) -> list[str]:
    """Every undeclared import and every edge outside ``allowed``, for the packages under
    ``src`` (each ``src/<pkg>/package.xml`` with Python files under ``src/<pkg>/``)."""
    problems = []
    stdlib = set(sys.stdlib_module_names)
    for package, own_allowed in allowed.items():
        root = src / package
        declared = _exec_depends(root / "package.xml")
        for dep in declared & set(allowed):
            if dep not in own_allowed:
                problems.append(f"{package}/package.xml declares {dep}: not an allowed edge")
        for path in sorted(root.rglob("*.py")):
            if path.name == "setup.py":
                continue
            where = path.relative_to(src)
            for name in sorted(_imports(path) - stdlib - {package, "__future__"}):
                if name in allowed:
                    if name not in own_allowed:
                        problems.append(f"{where} imports {name}: not an allowed edge")
                    elif name not in declared:
                        problems.append(f"{where} imports {name}, undeclared in package.xml")
                elif name in ROS_PACKAGES:
                    if name not in declared:
                        problems.append(f"{where} imports {name}, undeclared in package.xml")
                elif name in ROSDEP_KEYS:
                    if ROSDEP_KEYS[name] not in declared:
                        problems.append(f"{where} imports {name}: declare {ROSDEP_KEYS[name]}")
                elif name in OPTIONAL:
                    continue
                elif name in PIP_ONLY:
                    if PIP_ONLY[name] not in requirements:
                        problems.append(f"{where} imports {name}: {PIP_ONLY[name]} is not in "
                                        "requirements.in")
                else:
                    problems.append(f"{where} imports {name}: unknown dependency (add it to "
                                    "the tables of tests/workspace/test_workspace.py)")
    return problems


@pytest.mark.parametrize("package", PACKAGES)
def test_package_xml_parses_as_format_3_ament_python(package):
    manifest = parse_package(str(REPO / "src" / package / "package.xml"))
    assert manifest.name == package and manifest.package_format == 3
    assert manifest.get_build_type() == "ament_python"


def test_every_import_is_declared_and_edges_point_one_way():
    assert sorted(p.name for p in (REPO / "src").iterdir() if (p / "package.xml").is_file()) \
        == sorted(PACKAGES)
    assert dependency_problems(REPO / "src", ALLOWED_EDGES, _requirements()) == []


def _write_package(src: Path, name: str, depends: list[str], source: str) -> None:
    (src / name / name).mkdir(parents=True)
    deps = "".join(f"<exec_depend>{d}</exec_depend>" for d in depends)
    (src / name / "package.xml").write_text(
        f'<?xml version="1.0"?><package format="3"><name>{name}</name><version>0.1.0</version>'
        f'<description>x</description><maintainer email="m@example.com">m</maintainer>'
        f'<license>Apache-2.0</license>{deps}<export><build_type>ament_python</build_type>'
        f'</export></package>')
    (src / name / name / "core.py").write_text(source)


def test_the_dependency_check_fails_on_a_back_edge_and_an_undeclared_import(tmp_path):
    _write_package(tmp_path, "mka_msgs_py", [], "import numpy\n")
    _write_package(tmp_path, "mka_grasp", ["mka_msgs_py", "python3-numpy"],
                   "def f():\n    from mka_sim import scene\n")
    _write_package(tmp_path, "mka_sim", ["mka_msgs_py", "mka_grasp"],
                   "import mka_grasp\nimport mka_perception\n")
    allowed = {"mka_msgs_py": set(), "mka_grasp": {"mka_msgs_py"},
               "mka_perception": {"mka_msgs_py"},
               "mka_sim": {"mka_msgs_py", "mka_grasp", "mka_perception"}}
    _write_package(tmp_path, "mka_perception", ["mka_msgs_py"], "import mka_grasp\n")
    problems = dependency_problems(tmp_path, allowed, set())
    assert "mka_msgs_py/mka_msgs_py/core.py imports numpy: declare python3-numpy" in problems
    assert "mka_grasp/mka_grasp/core.py imports mka_sim: not an allowed edge" in problems
    assert "mka_perception/mka_perception/core.py imports mka_grasp: not an allowed edge" in problems
    assert ("mka_sim/mka_sim/core.py imports mka_perception, undeclared in package.xml"
            in problems)
    assert len(problems) == 4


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


def test_executable_names_follow_one_convention():
    """ROS programs (they start rclpy nodes) are snake_case, a single node ending in
    ``_node``; offline command-line tools (no rclpy) are ``mka-<verb>``."""
    for package in PACKAGES:
        for name, target in _console_scripts(package):
            module = REPO / "src" / package / (target.split(":")[0].replace(".", "/") + ".py")
            starts_nodes = "rclpy" in _imports(module) or module.name.endswith("_node.py")
            if starts_nodes:
                assert re.fullmatch(r"[a-z][a-z0-9_]*", name), f"{package}/{name}"
                assert name.endswith("_node") == module.name.endswith("_node.py"), name
            else:
                assert re.fullmatch(r"mka(-[a-z0-9]+)+", name), f"{package}/{name}"


def test_config_is_installed_with_mka_bringup():
    installed = REPO / "install" / "mka_bringup" / "share" / "mka_bringup" / "config"
    for yaml_file in (REPO / "config").glob("*.yaml"):
        assert (installed / yaml_file.name).exists(), f"{yaml_file.name} not installed"


@pytest.mark.parametrize("package", PACKAGES)
def test_core_modules_never_import_rclpy(package):
    offenders = [str(path.relative_to(REPO))
                 for path in (REPO / "src" / package / package).rglob("*.py")
                 if not NODE_MODULE.search(path.name) and path.name not in RCLPY_ADAPTERS
                 and "ros" not in path.parts and "rclpy" in _imports(path)]
    assert not offenders, f"core modules importing rclpy: {offenders}"


def _package_dirs():
    for init in sorted((REPO / "src").glob("*/*/**/__init__.py")):
        yield init.parent


@pytest.mark.parametrize("package_dir", list(_package_dirs()),
                         ids=lambda p: str(p.relative_to(REPO / "src")))
def test_package_docstring_lists_its_modules_truthfully(package_dir):
    """Every (sub)package's __init__ docstring names each of its modules and subpackages
    as ``:mod:`.name``` under "Modules:", and names no module that does not exist."""
    doc = ast.get_docstring(ast.parse((package_dir / "__init__.py").read_text())) or ""
    assert "Modules:" in doc, "no 'Modules:' list in the docstring"
    listed = set(re.findall(r":mod:`\.(\w+)`", doc.split("Modules:", 1)[1]))
    present = {p.stem for p in package_dir.glob("*.py") if not p.name.startswith("__")}
    present |= {p.name for p in package_dir.iterdir() if (p / "__init__.py").is_file()}
    assert listed == present
