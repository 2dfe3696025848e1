"""ament_python package awd_plant: the code is the repository's awd_plant/ (a symlink here),
the data its config/ (installed to share/awd_plant/config)."""

from pathlib import Path

from setuptools import setup

PACKAGE = "awd_plant"
HERE = Path(__file__).resolve().parent


def config_files() -> list[tuple[str, list[str]]]:
    out: dict[str, list[str]] = {}
    for path in sorted((HERE / "config").rglob("*.yaml")):
        rel = path.relative_to(HERE)
        out.setdefault(f"share/{PACKAGE}/{rel.parent}", []).append(str(rel))
    return sorted(out.items())


setup(
    name=PACKAGE,
    version="0.1.0",
    packages=[PACKAGE, f"{PACKAGE}.driveline"],
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        *config_files(),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    description="Virtual AWD vehicle and driveline plant",
    license="Apache-2.0",
    entry_points={"console_scripts": ["plant = awd_plant.node:main",
                                      "awd = awd_plant.cli:main"]},
)
