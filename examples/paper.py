"""Kövecses & Cleghorn (2004) from Python: Table 1 and Figs. 2–3.

    pip install ./crates/flexarm-py matplotlib     # from the repository root
    python examples/paper.py [OUT_DIR]             # figures into OUT_DIR (default out/python)

Prints Table 1 (the FE joint and tip rates after the capture for 5–20 elements, beside
the paper's printed values and the continuous solution, Eq. 26) and draws Fig. 2 (the
tip deflection over the first second) and Fig. 3 (the joint angle, with the intervals
where the joint is stuck). Without matplotlib it prints and skips the figures.
"""

import pathlib
import sys

import numpy as np

import flexarm

PAPER_TABLE_1 = {5: ("-0.002694259", "-0.356824511"), 10: ("-1.34875e-6", "-0.360333552"),
                 15: ("-1.10525e-9", "-0.360856424"), 20: ("-1.73e-12", "-0.361117939")}

s = flexarm.Scenario.paper()  # capture of 0.5 kg approaching at 0.76 m/s

# Table 1.
study = flexarm.convergence(s, elements=[5, 10, 15, 20])
print(f"{'N':>3}  {'q1_dot+ (rad/s)':>17}  {'paper':>13}  {'q6_dot+ (m/s)':>15}  {'paper':>13}")
for row in study["finite_element"]:
    joint, tip = PAPER_TABLE_1[row["elements"]]
    print(f"{row['elements']:>3}  {row['joint_rate']:>17.10g}  {joint:>13}  "
          f"{row['tip_rate']:>15.10f}  {tip:>13}")
c = study["continuous"]
print(f"continuous (Eq. 26): q1_dot+ = {c['joint_rate']:g}, q6_dot+ = {c['tip_rate']:.10f} m/s")

# The finite motion (Figs. 2–3): exact propagation, 10 s at 500 samples/s.
traj = flexarm.simulate(s)
m = traj.summary
print(f"\n{len(traj)} samples by {m['integrator']!r}: the joint sticks at "
      f"{m['settle_time']:.3f} s at {np.degrees(m['final_joint_angle']):.2f} deg; "
      f"peak tip deflection {1e3 * m['peak_tip_deflection']:.2f} mm")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no figures (pip install matplotlib)")
    sys.exit(0)

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python")
out.mkdir(parents=True, exist_ok=True)

first = traj.t <= 1.0
fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(traj.t[first], 1e3 * traj.tip_deflection[first])
ax.set(xlabel="time after the capture t (s)", ylabel="tip deflection q6 (mm)",
       title="Tip deflection (paper's Fig. 2)")
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(out / "fig2-tip-deflection.png", dpi=120)

fig, ax = plt.subplots(figsize=(7, 3.5))
ax.plot(traj.t, np.degrees(traj.joint_angle), label="joint angle")
ax.fill_between(traj.t, 0, 1, where=traj.stuck, transform=ax.get_xaxis_transform(),
                alpha=0.15, label="joint stuck")
ax.set(xlabel="time after the capture t (s)", ylabel="joint angle q1 (deg)",
       title="Joint angle (paper's Fig. 3)")
ax.legend()
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(out / "fig3-joint-angle.png", dpi=120)
print(f"figures: {out / 'fig2-tip-deflection.png'}, {out / 'fig3-joint-angle.png'}")
