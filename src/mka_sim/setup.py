from glob import glob

from setuptools import find_packages, setup

PACKAGE = "mka_sim"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/assets", sorted(glob(PACKAGE + "/assets/*.yaml"))),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="MKA cell maintainers",
    maintainer_email="maintainers@mka-cell.invalid",
    description="MuJoCo simulated cell: UR5 + Inspire-like hand + tools + RGB-D camera, the mujoco arm backend, recorder and closed-loop FGS/TPC evaluation.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "mka-sim-record = mka_sim.record:main",
            "mka-sim-eval = mka_sim.evaluate:main",
            "mka-sim-calibrate = mka_sim.calibrate:main",
            "mka-sim-fah = mka_sim.sim_fah:main",
            "mka-sim-visibility = mka_sim.visibility:main",
            "sim_cell_node = mka_sim.sim_cell_node:main",
        ],
        "mka_ur5_inspire.arm_backends": [
            "mujoco = mka_sim.backend:MujocoBackend",
        ],
    },
)
