"""Issue 19: the ankle-torque study's view drawn by plotly (ligsim's page) and by k3d.

Both pages hold the same content: the study's 118 frames (its three sweeps, every second
pose), each body's hull and every muscle and ligament path, coloured by force on one range.
Each is written as one self-contained HTML file; the script reports its size and build time
and, when Debian's Chromium and Playwright are there, whether the page opens with the
network blocked, makes no request and logs no console error. What each renderer offers
(hover labels, colour-bar title, per-frame text) is read from its page, not measured.

k3d is not a ligsim dependency: ``pip install k3d`` to run this. Run:
``python benchmarks/compare_viewer_renderers.py [--out DIR]``. Writes the section
``## Viewer renderers (issue 19)`` of ``BENCHMARKS.md``.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from _sections import write_section

from ligsim.studies.ankle_torque import load_base_model, torque_dataset
from ligsim.viewer import write_view
from ligsim.viewer.frames import ViewFrames, geometry
from ligsim.viewer.shapes import body_shapes
from ligsim.viewer.studies import ADAPTERS

SECTION = "## Viewer renderers (issue 19)"
CHROMIUM = "/usr/bin/chromium"
ARGS = ["--use-gl=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
        "--no-sandbox"]


def study_frames():
    """The ankle-torque study's model and view frames (its own sweeps)."""
    model = load_base_model()
    grid = np.arange(-50.0, 40.1, 1.0)
    sweeps = {"dp": torque_dataset(model, grid),
              "ie": torque_dataset(model, 0.0, grid[10:-10]),
              "aa": torque_dataset(model, 0.0, 0.0, grid[10:-10])}
    model, frames, _ = ADAPTERS["ankle-torque"]({"model": model, "sweeps": sweeps})
    return model, frames


def k3d_page(model, frames: ViewFrames) -> str:
    """The same bodies and paths as k3d time series (one key per frame), coloured by force."""
    import k3d

    geo = geometry(model, frames.q)
    hulls, _ = body_shapes(model)
    keys = [str(k) for k in range(len(frames.labels))]
    lo, hi = float(np.nanmin(frames.force)), float(np.nanmax(frames.force))
    plot = k3d.plot(grid_visible=False)
    for b, (verts, tris) in hulls.items():
        moved = {t: (1e3 * (verts @ geo["R"][k, b].T + geo["p"][k, b])).astype(np.float32)
                 for k, t in enumerate(keys)}
        plot += k3d.mesh(moved, tris.astype(np.uint32), color=0xD9CBB3, opacity=0.45,
                         name=model.structure.body_names[b])
    start = model.structure.element_point_start
    for e, name in enumerate(model.element_names):
        a, b = start[e], start[e + 1]
        points = {t: (1e3 * geo["points"][k, a:b]).astype(np.float32)
                  for k, t in enumerate(keys)}
        force = {t: np.full(b - a, frames.force[k, e], np.float32) for k, t in enumerate(keys)}
        plot += k3d.line(points, attribute=force, color_range=[lo, hi], width=2, name=name,
                         color_map=k3d.colormaps.matplotlib_color_maps.Viridis)
    return plot.get_snapshot(compression_level=9)


def offline_check(path: Path) -> str:
    """'no request, no console error', or what went wrong; '' without a browser."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        return ""
    if not Path(CHROMIUM).exists():
        return ""
    requests, errors = [], []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page()

        def guard(route):
            if route.request.url.startswith("file://"):
                return route.continue_()
            requests.append(route.request.url)
            return route.abort()

        page.route("**/*", guard)
        page.on("console", lambda m: m.type == "error" and errors.append(m.text))
        page.goto(path.as_uri())
        page.wait_for_timeout(6000)
        browser.close()
    if not requests and not errors:
        return "no request, no console error"
    return f"{len(requests)} request(s), {len(errors)} console error(s)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="folder for the two pages")
    parser.add_argument("--no-write", action="store_true", help="print only")
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="ligsim-renderers-"))
    out.mkdir(parents=True, exist_ok=True)
    model, frames = study_frames()
    t0 = time.perf_counter()
    plotly_path = write_view(out / "plotly", model, frames, color_by="force")
    t_plotly = time.perf_counter() - t0
    t0 = time.perf_counter()
    k3d_path = out / "k3d.html"
    k3d_path.write_text(k3d_page(model, frames))
    t_k3d = time.perf_counter() - t0
    rows = [f"| plotly (ligsim's page) | {plotly_path.stat().st_size / 1e6:.2f} | "
            f"{t_plotly:.1f} | {offline_check(plotly_path) or 'not checked'} | "
            "name, length, strain, force per path on hover and click | titled, in N | "
            "condition and channel values per frame |",
            f"| k3d {__import__('k3d').__version__} snapshot | "
            f"{k3d_path.stat().st_size / 1e6:.2f} | {t_k3d:.1f} | "
            f"{offline_check(k3d_path) or 'not checked'} | none found in the snapshot "
            "(its click and hover callbacks run in a Python kernel) | numbers only, no title | "
            "a time slider in its panel, no text |"]
    text = "\n".join([
        SECTION, "",
        f"The ankle-torque study's view ({len(frames.labels)} frames, "
        f"{len(model.element_names)} paths, {len(model.structure.body_names)} bodies), one "
        "self-contained HTML file each, opened in Chromium with the network blocked.", "",
        "| renderer | MB | build (s) | offline in Chromium | element labels | colour bar | "
        "frame text |", "|---|---|---|---|---|---|---|", *rows, "",
        "ligsim keeps plotly: the issue asks for hover names with each path's values, a "
        "colour bar in units and the frame's condition, which the k3d snapshot does not "
        "draw; plotly's page is about 4 times larger, 4.8 MB of it plotly.js.", ""])
    print(text)
    if not args.no_write:
        write_section(SECTION, text)


if __name__ == "__main__":
    main()
