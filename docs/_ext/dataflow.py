"""Draw the data flow of the front page (``_generated/dataflow.svg``) with matplotlib.

Each box is a stage and the subpackage that holds it; the arrows are what the stages
pass on. Drawn at build time, so the picture cannot drift from a file nobody reruns.
"""

from __future__ import annotations

from pathlib import Path

# (x, y, width, label, modules): centres in axes units, the page read top to bottom.
BOXES = {
    "log": (0.12, 0.93, 0.2, "rig log (CSV)", "identify"),
    "params": (0.38, 0.93, 0.24, "SEAParameters\n(+ uncertainty)", "model.parameters"),
    "target": (0.63, 0.93, 0.2, "ImpedanceTarget\nM_d s² + B_d s + K_d", "model.parameters"),
    "spec": (0.87, 0.93, 0.22, "ImpedanceSpec /\nDesignRequest", "model.spec, workflows.request"),
    "mixed": (0.14, 0.70, 0.24, "mixed H2/H∞\n(generic LMI synthesis)", "design.mixed, synthesis"),
    "specd": (0.39, 0.70, 0.2, "specification\ndesign", "design.spec"),
    "base": (0.62, 0.70, 0.2, "baselines\n+ tuning", "design.baselines, tuning"),
    "own": (0.86, 0.70, 0.2, "your own\ncontroller", "design.value.make_design"),
    "design": (0.5, 0.49, 0.4, "ImpedanceDesign: actuator, target, controller,\n"
               "verification, provenance, metrics", "design.value, design.file (save / load)"),
    "loop": (0.5, 0.31, 0.5, "loop engine: S, τ_L, e, ω_d, Z, passivity margin;\n"
             "continuous and sampled-data at the loop rate with its delay", "loop"),
    "judge": (0.5, 0.14, 0.56, "judge: metrics, robust analysis over the models,\n"
              "envelope, limb coupling, lower bounds", "analysis"),
    "deploy": (0.2, 0.14 - 0.17, 0.3, "deploy: runtime step,\nC export, schedules, stand-in",
               "deploy"),
    "report": (0.8, 0.14 - 0.17, 0.3, "report: plots, HTML;\nworkflows: reproduce, compare,\n"
               "sweeps (Dask)", "report, workflows, cli"),
}
ARROWS = [("log", "params"), ("params", "mixed"), ("params", "specd"), ("params", "base"),
          ("params", "own"), ("target", "mixed"), ("target", "specd"), ("target", "base"),
          ("spec", "specd"), ("spec", "base"), ("mixed", "design"), ("specd", "design"),
          ("base", "design"), ("own", "design"), ("design", "loop"), ("loop", "judge"),
          ("judge", "deploy"), ("judge", "report")]
HEIGHT = 0.1


def draw(path: Path) -> None:
    """Write the diagram as SVG to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyBboxPatch

    fig, ax = plt.subplots(figsize=(11, 7.4))
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.1, 1.0)
    ax.axis("off")
    for x, y, width, label, modules in BOXES.values():
        ax.add_patch(FancyBboxPatch((x - width / 2, y - HEIGHT / 2), width, HEIGHT,
                                    boxstyle="round,pad=0.006", fc="#eef3fa", ec="#3a5f8f"))
        ax.text(x, y + 0.012, label, ha="center", va="center", fontsize=8.5)
        ax.text(x, y - HEIGHT / 2 - 0.018, modules, ha="center", va="center", fontsize=7,
                family="monospace", color="#555555")
    for start, end in ARROWS:
        x0, y0 = BOXES[start][:2]
        x1, y1 = BOXES[end][:2]
        if abs(y0 - y1) < 1e-9:  # same row: side to side
            x0 += BOXES[start][2] / 2 * (1 if x1 > x0 else -1)
            x1 -= BOXES[end][2] / 2 * (1 if x1 > x0 else -1)
        else:
            y0 -= HEIGHT / 2 + 0.03
            y1 += HEIGHT / 2
        ax.annotate("", xy=(x1, y1), xytext=(x0, y0),
                    arrowprops={"arrowstyle": "->", "color": "#3a5f8f", "lw": 0.9})
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="svg", metadata={"Date": None})
    plt.close(fig)


def _on_builder_inited(app) -> None:
    draw(Path(app.srcdir) / "_generated" / "dataflow.svg")


def setup(app):
    app.connect("builder-inited", _on_builder_inited)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
