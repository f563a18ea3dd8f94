from setuptools import find_packages, setup

PACKAGE = "mka_perception"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="MKA cell maintainers",
    maintainer_email="maintainers@mka-cell.invalid",
    description="CMKA functional keypoint affordances: DINOv2 features, candidate proposal, learned selection, depth lifting, keypoint_node and fake_camera_node.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "keypoint_node = mka_perception.keypoint_node:main",
            "fake_camera_node = mka_perception.fake_camera_node:main",
            "mka-train = mka_perception.train:main",
            "mka-pretrain-backbone = mka_perception.pretrain_backbone:main",
            "mka-eval = mka_perception.evaluate:main",
            "mka-train-supervised = mka_perception.learning.supervised:main",
            "mka-ship-checkpoint = mka_perception.learning.provenance:main",
        ],
    },
)
