"""The gallery's order: the workflows in the order a new user meets them."""

from __future__ import annotations

ORDER = (
    "plot_reproduce_paper.py",
    "plot_design_from_spec.py",
    "plot_rig_to_c_code.py",
    "plot_compare_baselines.py",
    "plot_sweep_pareto_schedule.py",
    "plot_general_case.py",
)


class WorkflowOrder:
    """Sort key of sphinx-gallery: a listed script by its place, any other after them."""

    def __init__(self, src_dir: str) -> None:
        self.src_dir = src_dir

    def __call__(self, filename: str) -> tuple[int, str]:
        return (ORDER.index(filename) if filename in ORDER else len(ORDER), filename)

    def __repr__(self) -> str:
        return "WorkflowOrder"
