#!/usr/bin/env python3
"""A geometrically exact peer of flexarm's arm, built in Exudyn, and the reference CSVs.

The model (one per run) is built from a flexarm scenario's numbers:

* **hub**: a rigid body (``NodeRigidBody2D`` + ``ObjectRigidBody2D``, inertia ``J_r`` =
  ``arm.hub_inertia``) on a ``RevoluteJoint2D`` to ground at the origin. For a prescribed
  hub motion (``[hub] motion = "spin_up"``) a ``CoordinateConstraint`` between a ground
  coordinate and the hub angle prescribes flexarm's ``HubMotion::SpinUp`` profile
  (``crates/flexarm/src/dynamics/settings.rs``)::

      theta(t) = (W/T) [t^2/2 + (T/2pi)^2 (cos(2pi t/T) - 1)]   for t <= T
               = W (t - T/2)                                     for t >  T

* **link**: N ``ObjectANCFCable2D`` elements (``NodePoint2DSlope1`` nodes, coordinates
  r = (x, y) and slope r' = (x', y') at each node, cubic Hermite interpolation of r),
  rho*A = ``arm.linear_density``, EI = E*I from ``arm``. Exudyn's Cable2D is geometrically
  exact: axial strain eps = |r'| - 1, the material measure of curvature
  K = e3 . (r' x r'') / |r'|^2, virtual work of the elastic forces
  int (EA eps d(eps) + EI K d(K)) dx, the exact kinetic energy (1/2) int rhoA |r_t|^2 dx
  (constant consistent mass matrix). Full Gauss order (``useReducedOrderIntegration=0``:
  order 9 for the axial, order 5 for the bending term).
* **axial stiffness EA**: the link is extensible in Exudyn. EA = E*A with the scenario's
  ``arm.area`` when given (paper: 6.5e10 Pa * 3.175e-4 m^2 = 2.064e7 N; with rhoA = 0.874
  kg/m this is aluminium, rho = 2753 kg/m^3). The Kane-Ryan-Banerjee scenario gives no
  area: we take theirs, A = 4e-4 m^2 (rho = 3000 kg/m^3, rhoA = 1.2 kg/m), EA = 2.8e7 N
  (``--area`` overrides; ``--ea-factor`` scales EA for the sensitivity study).
* **clamp**: node 0's rigid marker (position and slope direction) is tied to the hub by a
  ``GenericJoint`` (x, y and the rotation about z constrained): the root is at the joint,
  the root tangent is the hub axis e1 (the stretch |r'_0| stays free).
* **tip mass**: a ``MassPoint2D`` (point mass, no rotary inertia) tied to the last node's
  position by two ``CoordinateConstraint``s; its mass is ``arm.tip_mass`` plus, for a
  capture, the object's mass (the captured object merges into the tip mass).
* **initial state**: flexarm's own post-event state from
  ``flexarm::dynamics::initial_state`` (the example ``crates/flexarm/examples/
  initial_state.rs``), q = (q1, d), v = (q1_t, d_t) with d the Hermite dofs (w_j, w'_j) of
  nodes j = 1..N in the hub-fixed frame. At the straight configuration (the capture starts
  from rest, q = 0) the mapping to ANCF coordinates is exact (Hermite cubics are the ANCF
  cable's interpolation): node j at x_j has position velocity (q1_t x_j + w_j_t) e2 and
  slope velocity (q1_t + w'_j_t) e2; node 0 has slope velocity q1_t e2; the hub turns at
  q1_t; the tip mass moves with node N. With ``--elements`` N on both sides the peer
  starts from exactly flexarm's discrete state.
* **integrator**: Exudyn's implicit generalized-alpha (index-3 constraints, dense LU),
  constant step ``--step``, no step adaptation; spectral radius
  ``--rho`` (default 0.9, Exudyn's default: a little numerical damping of the stiff axial
  modes only; rho = 1, the undamped trapezoidal rule, goes unstable on the spin-up at
  t = 10.8 s -- the known nonlinear instability of the trapezoidal rule with stiff axial
  modes -- and rho = 0.6 changes the spin-up peak by 1.6e-6 relative). Newton: modified
  Newton, relative tolerance 1e-8, absolute 1e-5 N (the residual's round-off floor with
  EA ~ 2e7 N is ~1e-7 N at rest; with the mass term M/(beta h^2) of the iteration matrix
  1e-5 N is ~1e-11 m per step). No friction, no damping, no gravity.
* **output**: hub angle q1 (rad) and the tip deflection in the hub frame,
  w_tip = -sin(q1) X_tip + cos(q1) Y_tip (m, the component of the tip position normal to
  the hub axis), recorded at every step and resampled onto the output grid.

Commands (run from the repository root; ``FLEXARM_INITIAL_STATE`` may name a built
``initial_state`` example binary, otherwise ``cargo run --release --example`` is used)::

    python tools/reference/exudyn_link.py run capture --speed 0.76 --elements 10 --step 6.25e-6
    python tools/reference/exudyn_link.py run spinup --elements 20 --step 5e-4
    python tools/reference/exudyn_link.py convergence   # the README's step studies
    python tools/reference/exudyn_link.py write [--only capture|spinup] [--speeds 0.76,3]

Solver knobs for experiments (environment): EXU_VERBOSE=1|2, EXU_ATOL, EXU_RTOL (Newton),
EXU_MODNEWTON=0 (full Newton), EXU_INDEX2=1, EXU_DENSE=0 (sparse LU).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "crates/flexarm/tests/data/exudyn"
CAPTURE = ROOT / "scenarios/paper-capture.toml"
SPINUP = ROOT / "scenarios/kane-spin-up.toml"
SPEEDS = [0.1, 0.76, 1.5, 3.0, 10.0]
KANE_AREA = 4.0e-4  # m^2, Kane, Ryan & Banerjee (1987): rho = 3000 kg/m^3, rhoA = 1.2 kg/m


def flexarm_initial_state(scenario: Path, elements: int, speed: float | None,
                          initial_state: str) -> dict:
    """flexarm's post-event state (q, v) for `scenario` with `elements` elements."""
    args = [str(scenario), "--elements", str(elements), "--initial-state", initial_state]
    if speed is not None:
        args += ["--velocity", f"0,{-speed!r}"]
    exe = os.environ.get("FLEXARM_INITIAL_STATE")
    if not exe:
        target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
        cand = target / "release/examples/initial_state"
        exe = str(cand) if cand.exists() else None
    cmd = [exe] + args if exe else ["cargo", "run", "-q", "--release", "-p", "flexarm",
                                    "--example", "initial_state", "--"] + args
    out = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def spin_up_angle(t: float, w: float, tt: float) -> float:
    """flexarm's HubMotion::SpinUp angle (settings.rs)."""
    if t <= tt:
        k = 2.0 * math.pi / tt
        return w / tt * (t * t / 2.0 + (math.cos(k * t) - 1.0) / (k * k))
    return w * (t - tt / 2.0)


def simulate(case: str, elements: int, step: float, duration: float, speed: float = 0.76,
             initial_state: str = "continuous", rho: float = 0.9, ea_factor: float = 1.0,
             area: float | None = None, reduced: int = 0, quiet: bool = True) -> dict:
    """One Exudyn run (generalized-alpha, constant `step`). Returns dict(t, q1, w, info)
    sampled at every step."""
    import exudyn as exu
    from exudyn.itemInterface import (CoordinateConstraint, GenericJoint, MarkerBodyRigid,
                                      MarkerNodeCoordinate, MarkerNodeRigid, NodePoint2D,
                                      NodePoint2DSlope1, NodePointGround, NodeRigidBody2D,
                                      ObjectANCFCable2D, ObjectGround, ObjectMassPoint2D,
                                      ObjectRigidBody2D, RevoluteJoint2D, SensorNode)

    scenario = CAPTURE if case == "capture" else SPINUP
    sc = tomllib.loads(scenario.read_text())
    arm = sc["arm"]
    length, rho_a = arm["length"], arm["linear_density"]
    ei = arm["youngs_modulus"] * arm["area_moment"]
    a = area if area is not None else arm.get("area", KANE_AREA if case == "spinup" else None)
    ea = arm["youngs_modulus"] * a * ea_factor
    j_r = arm["hub_inertia"]

    n = elements
    if case == "capture":
        st = flexarm_initial_state(scenario, n, speed, initial_state)
        v = st["v"]
        obj = st["object"]["inertia"]
        m_obj = obj["Mass"] if isinstance(obj, dict) and "Mass" in obj else 0.0
        assert st["event"]["contact"] == "Capture", "only captures are mapped"
        m_tip = st["arm"]["tip_mass"] + m_obj  # the captured object joins the tip mass
        assert all(abs(x) == 0.0 for x in st["q"]), "the mapping assumes q = 0 (straight)"
        xs = st["node_x"]
    else:
        v = [0.0] * (2 * n + 1)  # the hub is held at t = 0: nothing moves
        m_tip = arm["tip_mass"]
        xs = [length * j / n for j in range(n + 1)]
        hub = sc["hub"]
        w_spin, t_spin = hub["spin_rate"], hub["spin_up_time"]

    sc_exu = exu.SystemContainer()
    mbs = sc_exu.AddSystem()
    ground = mbs.AddObject(ObjectGround(referencePosition=[0, 0, 0]))
    n_ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
    m_ground_c = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))

    qd1 = v[0]
    # Hub: rigid body on a revolute joint at the origin (its mass is irrelevant).
    n_hub = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[0, 0, 0],
                                        initialVelocities=[0, 0, qd1]))
    o_hub = mbs.AddObject(ObjectRigidBody2D(nodeNumber=n_hub, mass=1.0, inertia=j_r))
    m_hub = mbs.AddMarker(MarkerBodyRigid(bodyNumber=o_hub, localPosition=[0, 0, 0]))
    m_gr = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=[0, 0, 0]))
    mbs.AddObject(RevoluteJoint2D(markerNumbers=[m_gr, m_hub]))

    # Link: ANCF cable nodes with flexarm's velocities mapped exactly.
    nodes = []
    for j in range(n + 1):
        x = xs[j]
        if j == 0:
            vel = [0.0, 0.0, 0.0, qd1]
        else:
            vel = [0.0, qd1 * x + v[2 * j - 1], 0.0, qd1 + v[2 * j]]
        nodes.append(mbs.AddNode(NodePoint2DSlope1(referenceCoordinates=[x, 0, 1, 0],
                                                   initialVelocities=vel)))
    for j in range(n):
        mbs.AddObject(ObjectANCFCable2D(length=xs[j + 1] - xs[j],
                                        massPerLength=rho_a,
                                        bendingStiffness=ei,
                                        axialStiffness=ea,
                                        useReducedOrderIntegration=reduced,
                                        nodeNumbers=[nodes[j], nodes[j + 1]]))
    # Clamp node 0 (position and tangent direction) to the hub.
    m_root = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[0]))
    mbs.AddObject(GenericJoint(markerNumbers=[m_root, m_hub], constrainedAxes=[1, 1, 0, 0, 0, 1]))

    if case == "spinup":
        m_hub_phi = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_hub, coordinate=2))

        def offset(mbs_, t, item, l_offset):
            return spin_up_angle(t, w_spin, t_spin)

        mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground_c, m_hub_phi],
                                           offsetUserFunction=offset))

    # Tip mass: a point mass moving with the last node.
    if m_tip > 0.0:
        vt = qd1 * xs[n] + v[2 * n - 1]
        n_mass = mbs.AddNode(NodePoint2D(referenceCoordinates=[xs[n], 0],
                                         initialVelocities=[0.0, vt]))
        mbs.AddObject(ObjectMassPoint2D(physicsMass=m_tip, nodeNumber=n_mass))
        for c in (0, 1):
            mt = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[n], coordinate=c))
            mm = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n_mass, coordinate=c))
            mbs.AddObject(CoordinateConstraint(markerNumbers=[mt, mm]))

    s_tip = mbs.AddSensor(SensorNode(nodeNumber=nodes[n], storeInternal=True, writeToFile=False,
                                     outputVariableType=exu.OutputVariableType.Position))
    s_hub = mbs.AddSensor(SensorNode(nodeNumber=n_hub, storeInternal=True, writeToFile=False,
                                     outputVariableType=exu.OutputVariableType.Coordinates))
    mbs.Assemble()

    ss = exu.SimulationSettings()
    steps = int(round(duration / step))
    ti = ss.timeIntegration
    ti.numberOfSteps = steps
    ti.endTime = duration
    ti.verboseMode = int(os.environ.get("EXU_VERBOSE", "0"))
    ti.newton.useModifiedNewton = bool(int(os.environ.get("EXU_MODNEWTON", "1")))
    ti.newton.relativeTolerance = float(os.environ.get("EXU_RTOL", "1e-8"))
    ti.newton.absoluteTolerance = float(os.environ.get("EXU_ATOL", "1e-5"))
    ti.generalizedAlpha.spectralRadius = rho
    ti.generalizedAlpha.computeInitialAccelerations = True
    ti.generalizedAlpha.useIndex2Constraints = bool(int(os.environ.get("EXU_INDEX2", "0")))
    ti.generalizedAlpha.useNewmark = ti.generalizedAlpha.useIndex2Constraints
    ti.adaptiveStep = False
    ss.solutionSettings.writeSolutionToFile = False
    ss.solutionSettings.sensorsWritePeriod = step
    ss.displayStatistics = False
    ss.displayComputationTime = False
    ss.linearSolverType = exu.LinearSolverType.EigenDense if os.environ.get("EXU_DENSE", "1") == "1" else exu.LinearSolverType.EigenSparse
    t0 = time.time()
    ok = mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha,
                          showHints=bool(os.environ.get("EXU_VERBOSE")))
    wall = time.time() - t0
    tip = mbs.GetSensorStoredData(s_tip)
    hubd = mbs.GetSensorStoredData(s_hub)
    t = tip[:, 0]
    q1 = hubd[:, 3]  # the hub body's angle
    w = -np.sin(q1) * tip[:, 1] + np.cos(q1) * tip[:, 2]
    info = dict(case=case, elements=n, step=step, duration=duration, speed=speed,
                initial_state=initial_state if case == "capture" else "rest (hub held)",
                rho_inf=rho, EA=ea, EI=ei, rhoA=rho_a, J_r=j_r, m_tip=m_tip,
                version=exu.config.Version() if hasattr(exu, "config") else exu.__version__,
                wall=wall, ok=ok, reduced=reduced, samples=len(t))
    if not quiet:
        print(f"{case} N={n} h={step:g} {info['initial_state']}: peak |w| = "
              f"{np.max(np.abs(w)):.7g} m, wall {wall:.1f} s", file=sys.stderr)
    return dict(t=t, q1=q1, w=w, info=info)


def resample(run: dict, dt: float, duration: float) -> tuple:
    grid = np.round(np.arange(0.0, duration + 0.5 * dt, dt), 9)
    return grid, np.interp(grid, run["t"], run["q1"]), np.interp(grid, run["t"], run["w"])


def peak(run: dict, until: float | None = None) -> float:
    m = np.ones_like(run["t"], dtype=bool) if until is None else run["t"] <= until + 1e-12
    return float(np.max(np.abs(run["w"][m])))


# --------------------------------------------------------------------------------------
# Converged settings (see `convergence` and the README).
CAPTURE_STEP = 6.25e-6     # s, the captures (10 elements): see the README's step study
CAPTURE_CHECK = 1.25e-5    # s, the same at twice the step: the step error estimate
SPIN_STEP = 5e-4           # s
SPIN_CONVERGED = 20        # elements (the N = 20)


def header(info: dict, command: str, columns: str, extra: str = "") -> str:
    lines = [
        f"# Exudyn {info['version']} geometrically exact peer of flexarm "
        f"(tools/reference/exudyn_link.py)",
        f"# case: {extra}",
        f"# ANCF Cable2D, rhoA = {info['rhoA']} kg/m, EI = {info['EI']:.6g} N m^2, "
        f"EA = {info['EA']:.6g} N, J_r = {info['J_r']} kg m^2, tip mass = {info['m_tip']} kg",
        f"# generalized-alpha, spectral radius {info['rho_inf']}, constant step "
        f"{info['step']:g} s, modified Newton rtol 1e-8 atol 1e-5 N; no friction, no damping",
        f"# command: {command}",
        "# w = tip deflection in the hub frame (m), q1 = hub angle (rad)",
        columns,
    ]
    return "\n".join(lines) + "\n"


def write_capture(speed: float, dt_out: float = 0.002) -> Path:
    duration = 1.0
    runs = {
        "n10_continuous": simulate("capture", 10, CAPTURE_STEP, duration, speed, "continuous"),
        "n10_continuous_2h": simulate("capture", 10, CAPTURE_CHECK, duration, speed,
                                      "continuous"),
        "n10_projected_2h": simulate("capture", 10, CAPTURE_CHECK, duration, speed,
                                     "projected"),
    }
    cols = ["t"]
    data = []
    for key, run in runs.items():
        g, q1, w = resample(run, dt_out, duration)
        if not data:  # the hub angle of the reference run only (size)
            data += [g, q1]
            cols += [f"q1_{key}"]
        cols += [f"w_{key}"]
        data += [w]
    info = runs["n10_continuous"]["info"]
    name = DATA / f"capture_v{speed:g}.csv"
    text = header(info, "python tools/reference/exudyn_link.py write",
                  ",".join(cols),
                  f"capture of the paper's experiment (scenarios/paper-capture.toml), object "
                  f"approaching at {speed:g} m/s, 1 s, 10 elements; columns per run: "
                  f"flexarm's `continuous` initial state at step {CAPTURE_STEP:g} s (the "
                  f"reference) and at {CAPTURE_CHECK:g} s (`_2h`: its difference is ~3x the "
                  f"reference's step error), `projected` at {CAPTURE_CHECK:g} s; "
                  f"samples every {dt_out * 1e3:g} ms (the scenario's 500 samples/s)")
    rows = [f"{d[0]:.3f}," + ",".join(f"{x:.9f}" for x in d[1:]) for d in zip(*data)]
    name.write_text(text + "\n".join(rows) + "\n")
    for key, run in runs.items():
        print(f"capture v={speed:g} {key}: peak |w| (1 s, every step) = {peak(run):.7g} m, "
              f"wall {run['info']['wall']:.1f} s", file=sys.stderr)
    return name


def write_spinup(dt_out: float = 0.02) -> Path:
    duration = 20.0
    runs = {"n10": simulate("spinup", 10, SPIN_STEP, duration),
            f"n{SPIN_CONVERGED}": simulate("spinup", SPIN_CONVERGED, SPIN_STEP, duration)}
    cols = ["t"]
    data = []
    for key, run in runs.items():
        g, q1, w = resample(run, dt_out, duration)
        if not data:
            data += [g, q1]
            cols += ["q1"]
        cols += [f"w_{key}"]
        data += [w]
    info = runs["n10"]["info"]
    name = DATA / "kane_spin_up.csv"
    text = header(info, "python tools/reference/exudyn_link.py write", ",".join(cols),
                  "Kane-Ryan-Banerjee spin-up (scenarios/kane-spin-up.toml), hub angle "
                  "prescribed by flexarm's spin_up profile, 20 s, 10 and "
                  f"{SPIN_CONVERGED} elements; EA from A = {KANE_AREA} m^2 (Kane et al.); "
                  f"samples every {dt_out * 1e3:g} ms (the scenario's 50 samples/s)")
    rows = [f"{d[0]:.2f},{d[1]:.9f}," + ",".join(f"{x:.9f}" for x in d[2:]) for d in zip(*data)]
    name.write_text(text + "\n".join(rows) + "\n")
    for key, run in runs.items():
        g, _, w = resample(run, dt_out, duration)
        print(f"spin-up {key}: peak |w| every step {peak(run):.7g} m, at 50/s "
              f"{np.max(np.abs(w)):.7g} m, wall {run['info']['wall']:.1f} s", file=sys.stderr)
    return name


def convergence(only: str | None = None) -> None:
    """The README's convergence tables (peak |w_tip| over the run)."""
    if only != "spinup":
        convergence_capture()
    if only != "capture":
        convergence_spinup()


def convergence_capture() -> None:
    """The step study of the 10-element capture (the mesh's top modes set the step)."""
    print("## capture, 10 elements, 0.1 m/s, `continuous`: step study\n")
    print("| step (s) | peak |w| every step (m) | max |w(h) - w(2h)| at 2 ms, % of peak |")
    print("|---|---|---|")
    prev = None
    for h in (1e-4, 5e-5, 2.5e-5, 1.25e-5, 6.25e-6):
        run = simulate("capture", 10, h, 1.0, 0.1, "continuous")
        _, _, w = resample(run, 0.002, 1.0)
        d = "" if prev is None else f"{100 * np.max(np.abs(w - prev)) / np.max(np.abs(w)):.3g}"
        print(f"| {h:g} | {peak(run):.7g} | {d} |")
        sys.stdout.flush()
        prev = w


def convergence_spinup() -> None:
    print("\n## spin-up, peak |w_tip| over 20 s (m)\n")
    print("| N | step (s) | rho_inf | EA factor | peak (every step) | peak (50/s) | vs first row |")
    print("|---|---|---|---|---|---|---|")
    rows = []
    for n, h, rho, eaf in [(20, 1e-3, 0.9, 1.0), (10, 1e-3, 0.9, 1.0), (20, 2e-3, 0.9, 1.0),
                           (20, 5e-4, 0.9, 1.0), (40, 1e-3, 0.9, 1.0), (20, 1e-3, 0.6, 1.0),
                           (20, 1e-3, 0.9, 0.1), (20, 1e-3, 0.9, 10.0)]:
        run = simulate("spinup", n, h, 20.0, rho=rho, ea_factor=eaf)
        _, _, w50 = resample(run, 0.02, 20.0)
        rows.append((n, h, rho, eaf, peak(run), float(np.max(np.abs(w50)))))
        ref = rows[0][4]
        p = rows[-1][4]
        print(f"| {n} | {h:g} | {rho:g} | {eaf:g} | {p:.7g} | {rows[-1][5]:.7g} | "
              f"{100 * (p - ref) / ref:+.5f} % |")
        sys.stdout.flush()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="one run, CSV of every step on stdout")
    r.add_argument("case", choices=["capture", "spinup"])
    r.add_argument("--speed", type=float, default=0.76)
    r.add_argument("--elements", type=int, default=10)
    r.add_argument("--step", type=float, default=None)
    r.add_argument("--duration", type=float, default=None)
    r.add_argument("--initial-state", default="continuous",
                   choices=["continuous", "projected", "finite_element"])
    r.add_argument("--rho", type=float, default=0.9)
    r.add_argument("--ea-factor", type=float, default=1.0)
    r.add_argument("--area", type=float, default=None)
    r.add_argument("--reduced", type=int, default=0)
    cv = sub.add_parser("convergence", help="print the convergence tables")
    cv.add_argument("--only", choices=["capture", "spinup"], default=None)
    w = sub.add_parser("write", help="write the reference CSVs")
    w.add_argument("--only", choices=["capture", "spinup"], default=None)
    w.add_argument("--speeds", default=None, help="comma-separated subset of the speeds")
    args = ap.parse_args()
    if args.cmd == "run":
        step = args.step or (CAPTURE_STEP if args.case == "capture" else SPIN_STEP)
        dur = args.duration or (1.0 if args.case == "capture" else 20.0)
        run = simulate(args.case, args.elements, step, dur, args.speed, args.initial_state,
                       args.rho, args.ea_factor, args.area, args.reduced, quiet=False)
        print("t,q1,w")
        for t, q, x in zip(run["t"], run["q1"], run["w"]):
            print(f"{t:.6f},{q:.10e},{x:.10e}")
    elif args.cmd == "convergence":
        convergence(args.only)
    else:
        DATA.mkdir(parents=True, exist_ok=True)
        if args.only in (None, "capture"):
            speeds = [float(x) for x in args.speeds.split(",")] if args.speeds else SPEEDS
            for s in speeds:
                print(write_capture(s), file=sys.stderr)
        if args.only in (None, "spinup"):
            print(write_spinup(), file=sys.stderr)


if __name__ == "__main__":
    main()
