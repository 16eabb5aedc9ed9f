"""Preset robots: the paper's 3-DOF arm and a 7-DOF arm (KUKA LBR iiwa 14 DH table), rigid or with
flexible joints."""
from importlib import resources

from ._core import Robot

__all__ = ["paper3", "arm7", "arm7_flex", "preset_path"]


def preset_path(name: str) -> str:
    """Path of a preset's robot file (YAML) shipped with the package."""
    path = resources.files("psofnn") / "data" / f"{name}.yaml"
    if not path.is_file():
        raise ValueError(f"preset robot '{name}': unknown (known: paper3, arm7, arm7_flex)")
    return str(path)


def paper3() -> Robot:
    """The paper's 3R arm (L1 = L2 = 0.14 m, L3 = 0.10 m) with docs/design.md §5 limits and flexibility."""
    return Robot.from_yaml(preset_path("paper3"))


def arm7() -> Robot:
    """A 7-DOF arm on the KUKA LBR iiwa 14 R820 DH table with rigid joints and the data-sheet limits."""
    return Robot.from_yaml(preset_path("arm7"))


def arm7_flex() -> Robot:
    """arm7 with harmonic-drive-like elastic joints 1-5 (stiffness, damping, rotor inertia per joint; the
    robot file documents the values)."""
    return Robot.from_yaml(preset_path("arm7_flex"))
