"""ament_python package awd_ecu: the code is the repository's awd_ecu/ (a symlink here)."""

from setuptools import setup

PACKAGE = "awd_ecu"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=[PACKAGE],
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    description="Virtual AWD torque-distribution ECU",
    license="Apache-2.0",
    entry_points={
        "console_scripts": ["ecu = awd_ecu.node:main"],
        # the plant finds the ECU through these groups, never by importing it
        "awd.strategies": ["passive = awd_ecu.strategy:PassiveStrategy",
                           "fixed = awd_ecu.strategy:FixedStrategy"],
        "awd.ecu": ["default = awd_ecu.core:EcuCore"],
        "awd.ecu_node": ["default = awd_ecu.node:EcuNode"],
    },
)
