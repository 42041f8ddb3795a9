"""The ``slipdamp modes`` job: both linear limits, DIR/modes.json and the mode-shape figures."""

from __future__ import annotations

from pathlib import Path

from ..figures.modeshapes import plot_mode_shapes
from ..io import write_json
from ..modes.report import ModalReport


def write_modes(modal: ModalReport, out_dir: Path, figure: bool = True) -> list[Path]:
    """Write DIR/modes.json and the mode-shape figure(s); return the paths written."""
    out_dir.mkdir(parents=True, exist_ok=True)
    written = [write_json(out_dir / "modes.json", modal.to_dict())]
    if figure:
        for name, res in (("mode_shapes.png", modal.stuck), ("mode_shapes_open.png", modal.open)):
            if res is not None:
                plot_mode_shapes(modal.model, res, path=out_dir / name)
                written.append(out_dir / name)
    return written
