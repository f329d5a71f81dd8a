#!/usr/bin/env python3
"""flexarm's `linear`, `stiffened` and `paper` models against the Exudyn peer.

For each case of ``exudyn_link.py`` (the captures at 0.1 ... 10 m/s, the Kane-Ryan-Banerjee
spin-up) this runs ``flexarm simulate`` at 10 elements with RADAU5 on a scenario written
to a temporary directory (the repository's scenario with ``[friction]`` and ``[damping]``
removed and ``[object] velocity``, ``[simulation] model / duration / initial_state /
sample_rate`` replaced) and prints the maximum difference of the tip deflection from the
peer's 10-element run (the CSVs in ``crates/flexarm/tests/data/exudyn/``) over the first
second (captures) or the whole 20 s (spin-up), in % of the peer's peak |w_tip|.

    python tools/reference/compare_flexarm.py [--flexarm PATH] [--initial-state continuous]

``--flexarm`` names the CLI binary (default ``$CARGO_TARGET_DIR/release/flexarm``, else
``cargo run --release -p flexarm-cli --``). Not used by ``cargo test``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "crates/flexarm/tests/data/exudyn"
SPEEDS = [0.1, 0.76, 1.5, 3.0, 10.0]
MODELS = ["linear", "stiffened", "paper"]


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(v)


def toml_dump(d: dict, prefix: str = "") -> str:
    """A minimal TOML writer for the scenarios' tables."""
    scalars = {k: v for k, v in d.items() if not isinstance(v, dict)}
    tables = {k: v for k, v in d.items() if isinstance(v, dict)}
    out = ""
    if prefix:
        out += f"[{prefix}]\n"
    out += "".join(f"{k} = {toml_value(v)}\n" for k, v in scalars.items())
    for k, v in tables.items():
        out += "\n" + toml_dump(v, f"{prefix}.{k}" if prefix else k)
    return out


def read_peer(name: str) -> tuple[np.ndarray, dict]:
    path = DATA / name
    lines = [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]
    cols = lines[0].split(",")
    arr = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    return arr, {c: i for i, c in enumerate(cols)}


def run_flexarm(exe: list[str], scenario: dict, tmp: Path, tag: str) -> dict:
    path = tmp / f"{tag}.toml"
    path.write_text(toml_dump(scenario))
    out = tmp / f"out-{tag}"
    p = subprocess.run(exe + ["simulate", str(path), "--out", str(out), "--elements", "10",
                              "--integrator", "radau5", "--quiet"],
                       cwd=ROOT, capture_output=True, text=True)
    if p.returncode not in (0, 1):
        raise RuntimeError(p.stderr)
    traj = out / "trajectory.csv"
    lines = traj.read_text().splitlines()
    cols = lines[0].split(",")
    arr = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    summary = json.loads((out / "summary.json").read_text())
    return dict(t=arr[:, cols.index("t")], w=arr[:, cols.index("tip_deflection")],
                q1=arr[:, cols.index("joint_angle")], summary=summary, code=p.returncode,
                stderr=p.stderr.strip())


def difference(run: dict, t_peer: np.ndarray, w_peer: np.ndarray, until: float) -> str:
    peak = np.max(np.abs(w_peer[t_peer <= until + 1e-9]))
    t_end = run["t"][-1]
    m = t_peer <= min(until, t_end) + 1e-9
    w = np.interp(t_peer[m], run["t"], run["w"])
    d = 100 * np.max(np.abs(w - w_peer[m])) / peak
    if run["code"] == 1 and t_end < until - 1e-9:
        stop = (run["summary"].get("failure") or {}).get("time", t_end)
        return f"stops at {stop * 1e3:.2g} ms (max diff {d:.3g} % before)"
    if not np.all(np.isfinite(w)):
        return "non-finite"
    return f"{d:.3g} %"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--flexarm", default=None)
    ap.add_argument("--initial-state", default="continuous", choices=["continuous", "projected"])
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--only", choices=["capture", "spinup"], default=None)
    ap.add_argument("--speeds", default=None, help="comma-separated subset of the speeds")
    args = ap.parse_args()
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe_path = args.flexarm or (target / "release/flexarm")
    exe = [str(exe_path)] if Path(exe_path).exists() else \
        ["cargo", "run", "-q", "--release", "-p", "flexarm-cli", "--"]
    models = args.models.split(",")
    col = "w_n10_continuous" if args.initial_state == "continuous" else "w_n10_projected_2h"
    print(f"| case | peer peak |w| (m) | w_max/l | peer step error | "
          + " | ".join(f"`{m}`" for m in models) + " |")
    print("|---|---|---|---|" + "---|" * len(models))
    with tempfile.TemporaryDirectory() as tmpd:
        tmp = Path(tmpd)
        # Spin-up.
        peer, c = read_peer("kane_spin_up.csv") if args.only != "capture" else (None, None)
        base = tomllib.loads((ROOT / "scenarios/kane-spin-up.toml").read_text())
        cells = []
        for m in (models if args.only != "capture" else []):
            sc = json.loads(json.dumps(base))
            sc["simulation"].update(model=m, integrator="radau5")
            r = run_flexarm(exe, sc, tmp, f"kane-{m}")
            cells.append(difference(r, peer[:, c["t"]], peer[:, c["w_n10"]], 20.0)
                         + f", peak {np.max(np.abs(r['w'])):.6g}")
        if args.only != "capture":
            pk = np.max(np.abs(peer[:, c["w_n10"]]))
            err = 100 * np.max(np.abs(peer[:, c["w_n10"]] - peer[:, c["w_n20"]])) / pk
            print(f"| Kane spin-up (20 s) | {pk:.6g} | {pk / 10:.3f} | N=10 vs 20: {err:.3g} % | "
                  + " | ".join(cells) + " |")
            sys.stdout.flush()
        if args.only == "spinup":
            return
        # Captures.
        base = tomllib.loads((ROOT / "scenarios/paper-capture.toml").read_text())
        for k in ("friction", "damping"):
            base.pop(k, None)
        for v in ([float(x) for x in args.speeds.split(",")] if args.speeds else SPEEDS):
            peer, c = read_peer(f"capture_v{v:g}.csv")
            cells = []
            for m in models:
                sc = json.loads(json.dumps(base))
                sc["object"]["velocity"] = [0.0, -v]
                sc["simulation"].update(model=m, duration=1.0, integrator="radau5",
                                        initial_state=args.initial_state, sample_rate=500.0)
                r = run_flexarm(exe, sc, tmp, f"cap-{v:g}-{m}")
                cells.append(difference(r, peer[:, c["t"]], peer[:, c[col]], 1.0))
            pk = np.max(np.abs(peer[:, c[col]]))
            err = 100 * np.max(np.abs(peer[:, c["w_n10_continuous"]]
                                      - peer[:, c["w_n10_continuous_2h"]])) / pk / 2.3
            print(f"| capture {v:g} m/s (1 s) | {pk:.6g} | {pk / 0.725:.3f} | ~{err:.2g} % | "
                  + " | ".join(cells) + " |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
