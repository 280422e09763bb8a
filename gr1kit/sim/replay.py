"""The replay page: one self-contained HTML file that plays a simulation back.

The page (the template ``replay.html`` beside this module) draws the
world, the occupancy grid as it filled in, the regions of the map as they
were found, the workspace boundary, the laser's last scan and the robot
moving (and the objects a sensor sees, such as the paper's cone, while
they are there), and shows each step's state: region, goal, controller, inputs and
outputs; a slider, play and pause, and step buttons move through it.  The
data and the script are inside the file: it needs no network.
"""
from __future__ import annotations

import html
import json
import os
from importlib import resources

from ..files import read_json, write_text_atomic
from ..maps import make_region, workspace_boundary

__all__ = ["write_replay", "replay_data"]


def _ring(poly) -> list:
    return [[round(float(x), 3), round(float(y), 3)] for x, y in list(poly.exterior.coords)[:-1]]


def _trace(out) -> list:
    rows = []
    with open(os.path.join(out, "trace.jsonl"), encoding="utf-8") as fh:
        for line in fh:
            if line.strip():
                rows.append(json.loads(line))
    return rows


def replay_data(scenario, binding, out) -> dict:
    """Gather the page's data: the world, the grid's changes step by step,
    the regions with the step each joined the map, the ticks and the trace."""
    trace = _trace(out)
    summary = read_json(os.path.join(out, "summary.json"))
    joined = {e["region"]: e["step"] + 1 for e in summary["resyntheses"] if e["realizable"]}
    base = scenario.loaded.map
    regions = [{"name": r.name, "ring": _ring(r.polygon), "from_step": 0, "found": False}
               for r in base.regions]
    grown = list(base.regions)
    boundaries = [{"from_step": 0, "rings": [_ring_of(r) for r in workspace_boundary(grown)]}]
    for name, ring in binding.added:
        r = make_region(name, ring)
        grown.append(r)
        regions.append({"name": name, "ring": _ring(r.polygon),
                        "from_step": joined.get(name, 0), "found": True})
        boundaries.append({"from_step": joined.get(name, 0),
                           "rings": [_ring_of(b) for b in workspace_boundary(grown)]})
    steps = [{"step": row["step"], "controller": row["controller"], "state": row["state"],
              "region": row["region"], "goal_id": row["goal_id"], "inputs": row["inputs"],
              "outputs": row["outputs"]} for row in trace]
    events = []
    for f in binding.log["frames"]:
        events.append({"step": f["step"], "text": f"step {f['step']}: {f['region']} found in"
                       f" {f['from']}, {f['kind']} {f['width']:.2f} x {f['depth']:.2f} m"
                       f" ({f['fate'] or 'reported'})"})
    for e in summary["resyntheses"]:
        if e["realizable"]:
            events.append({"step": e["step"] + 1, "text": f"step {e['step'] + 1}: controller"
                           f" {e['new_controller']} resumes, history "
                           + ("certified" if e["history"]["passed"] else "NOT certified")})
    for s in binding.log["steps"]:
        on = sorted(k for k, v in (s.get("actions") or {}).items()
                    if v and k != "re_synthesize")
        if on:
            events.append({"step": s["step"], "text": f"step {s['step']}: {', '.join(on)}"})
    events.sort(key=lambda e: e["step"])
    ticks = [round(float(v), 3) for row in binding.log["ticks"] for v in row]
    g = binding.grid
    world = scenario.world
    task = scenario.loaded.compiled.spec.name
    return {"title": f"gr1kit simulate: {task}",
            "subtitle": f"{len(trace) - 1} steps, {binding.t:.1f} s simulated,"
                        f" {len(binding.added)} regions added; scenario"
                        f" {os.path.basename(scenario.path)}",
            "world": {"areas": [_ring(a.polygon) for a in world.areas]},
            "grid": {"x0": g.x0, "y0": g.y0, "cell": g.cell, "width": g.width,
                     "height": g.height, "steps": binding.log["grid"][:len(trace)]},
            "regions": regions, "boundaries": boundaries, "ticks": ticks,
            "steps": steps, "scans": binding.log["scans"][:len(trace)],
            "frames": [{"step": f["step"], "polygon": f["polygon"]}
                       for f in binding.log["frames"]],
            "objects": [{"at": list(e.point), "from": e.start, "until": e.until,
                         "sensor": e.sensor} for e in scenario.events if e.kind == "sees"],
            "events": events, "robot": {"radius": scenario.robot.radius}}


def _ring_of(ring) -> list:
    return [[round(float(x), 3), round(float(y), 3)] for x, y in list(ring.coords)[:-1]]


def write_replay(scenario, binding, out) -> str:
    """Write ``out/replay.html``; return its path."""
    data = replay_data(scenario, binding, out)
    template = resources.files(__package__).joinpath("replay.html").read_text(encoding="utf-8")
    text = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    page = template.replace("{{TITLE}}", html.escape(data["title"])).replace("{{DATA}}", text)
    path = os.path.join(out, "replay.html")
    write_text_atomic(path, page)
    return path
