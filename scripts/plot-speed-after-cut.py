#!/usr/bin/python3
"""Draws the paper's observation — after the rpm cut the boat loses speed faster in waves than in
calm water — from the CSV of `harbour speed-cut` (python3-matplotlib, Debian).

usage: plot-speed-after-cut.py SPEED.csv OUT.png|OUT.svg
   or: scripts/speed-after-cut.sh  (runs harbour speed-cut, then this, into docs/; Debian's /usr/bin/python3)
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

TITLES = {
    "straight": "Straight run on the berth heading (head seas), 600 rpm cut at t = 0",
    "docking": "Docking demonstrator, rpm cut when docked or past the berth (t = 0)",
}
COLOURS = {"calm": "tab:blue", "waves": "tab:red"}


def fail(msg):
    print(f"plot-speed-after-cut: {msg}", file=sys.stderr)
    sys.exit(2)


def read(path):
    series = {}
    try:
        with open(path, newline="") as f:
            rows = csv.DictReader(f)
            need = {"experiment", "condition", "t_s", "u_mps", "rpm"}
            if rows.fieldnames is None or not need <= set(rows.fieldnames):
                fail(f"{path}: expected the header experiment,condition,t_s,u_mps,rpm")
            for n, row in enumerate(rows, start=2):
                try:
                    t, u = float(row["t_s"]), float(row["u_mps"])
                except (TypeError, ValueError):
                    fail(f"{path}:{n}: t_s and u_mps must be numbers")
                series.setdefault((row["experiment"], row["condition"]), ([], []))
                series[(row["experiment"], row["condition"])][0].append(t)
                series[(row["experiment"], row["condition"])][1].append(u)
    except OSError as e:
        fail(f"cannot read {path}: {e.strerror}")
    if not series:
        fail(f"{path}: no rows")
    return series


def speed_at(ts, us, t):
    return min(zip(ts, us), key=lambda p: abs(p[0] - t))[1]


def main():
    if len(sys.argv) != 3:
        fail("usage: plot-speed-after-cut.py SPEED.csv OUT.png|OUT.svg")
    series = read(sys.argv[1])
    experiments = [e for e in ("straight", "docking") if any(k[0] == e for k in series)]
    fig, axes = plt.subplots(len(experiments), 1, figsize=(8, 3.6 * len(experiments)), squeeze=False)
    for ax, exp in zip(axes[:, 0], experiments):
        for cond in ("calm", "waves"):
            if (exp, cond) not in series:
                continue
            ts, us = series[(exp, cond)]
            u0 = speed_at(ts, us, 0.0)
            u30 = speed_at(ts, us, 30.0)
            label = f"{cond}: {u0:.2f} m/s at the cut, {u30:.2f} m/s 30 s later"
            ax.plot(ts, us, color=COLOURS[cond], label=label, linewidth=1.6)
        ax.axvline(0.0, color="black", linewidth=0.8, linestyle="--")
        ax.axhline(0.0, color="grey", linewidth=0.6)
        left = max(min(min(series[k][0]) for k in series if k[0] == exp), -40.0)
        ax.set_xlim(left=left)
        shown = [u for k in series if k[0] == exp for t, u in zip(*series[k]) if t >= left]
        ax.set_ylim(min(0.0, min(shown)) - 0.05, max(shown) + 0.1)
        ax.set_title(TITLES.get(exp, exp), fontsize=10)
        ax.set_xlabel("time after the rpm cut (s)")
        ax.set_ylabel("surge speed u (m/s)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    fig.suptitle("Speed after the rpm cut: calm water vs regular head seas\n"
                 "(a = 0.1 m, λ/L = 0.5; the mean drift force enters the equations of motion)",
                 fontsize=10)
    fig.tight_layout()
    try:
        fig.savefig(sys.argv[2], dpi=110)
    except OSError as e:
        fail(f"cannot write {sys.argv[2]}: {e.strerror}")
    print(f"plot-speed-after-cut: wrote {sys.argv[2]}")


if __name__ == "__main__":
    main()
