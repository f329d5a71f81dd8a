"""A parameter study from Python: the approach speed of the captured object.

    pip install ./crates/flexarm-py matplotlib     # from the repository root
    python examples/approach_speed.py [OUT_DIR]    # figure into OUT_DIR (default out/python)

Sweeps `object.velocity.1` (the approach speed y0, the paper's experiment has −0.76 m/s)
with the finite motion at every point, on all cores: the post-capture tip rate (linear
in the speed, Eq. 26), the peak tip deflection and root bending moment, and where the
hub comes to rest. The columns are those of `flexarm sweep`'s sweep.csv.
"""

import pathlib
import sys

import numpy as np

import flexarm

s = flexarm.Scenario.paper()
speeds = np.linspace(-1.5, -0.1, 15)  # m/s
rows = flexarm.sweep(s, {"object.velocity.1": speeds}, simulate=True)

print(f"{'y0 (m/s)':>9}  {'q6_dot+ (m/s)':>13}  {'peak tip (mm)':>13}  "
      f"{'peak M(0) (N m)':>15}  {'rest at (deg)':>13}  {'stuck at (s)':>12}")
for i in range(len(rows["point"])):
    print(f"{rows['object.velocity.1'][i]:>9.3f}  {rows['continuous_tip_rate'][i]:>13.6f}  "
          f"{1e3 * rows['peak_tip_deflection'][i]:>13.3f}  {rows['peak_root_moment'][i]:>15.4f}  "
          f"{np.degrees(rows['final_joint_angle'][i]):>13.3f}  {rows['settle_time'][i]:>12.3f}")

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: no figure (pip install matplotlib)")
    sys.exit(0)

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/python")
out.mkdir(parents=True, exist_ok=True)
speed = -rows["object.velocity.1"]
fig, axes = plt.subplots(1, 3, figsize=(11, 3.4))
for ax, (y, label) in zip(axes, [
    (1e3 * rows["peak_tip_deflection"], "peak tip deflection (mm)"),
    (rows["peak_root_moment"], "peak root moment M(0) (N m)"),
    (np.degrees(rows["final_joint_angle"]), "final joint angle (deg)"),
]):
    ax.plot(speed, y, "o-")
    ax.axvline(0.76, color="gray", lw=0.8, ls="--")
    ax.set(xlabel="approach speed |y0| (m/s)", ylabel=label)
    ax.grid(alpha=0.3)
fig.suptitle("Capture at increasing approach speed (dashed: the paper's 0.76 m/s)")
fig.tight_layout()
fig.savefig(out / "approach-speed.png", dpi=120)
print(f"figure: {out / 'approach-speed.png'}")
