#!/usr/bin/python3
"""Builds the harbour demo report (report/index.html + PNG figures) from the run log and the
trainer's report folders. Debian's python3-matplotlib draws the figures (docs/report.md says
why). Units: the log holds SI and radians; figures show metres, degrees, rpm and seconds.

usage: harbour_report.py --db LOG.db --out REPORT_DIR [--train-dir calm=DIR --train-dir waves=DIR]
                         [--predictions PREDICTIONS.json] [--beyond BEYOND.json] [--title TEXT]
"""
import argparse
import html
import json
import math
import os
import sqlite3
import sys

import matplotlib

matplotlib.use("Agg")  # no display: files only
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

DEG = 180.0 / math.pi


def fail(msg):
    print(f"harbour report: {msg}", file=sys.stderr)
    sys.exit(2)


def read_runs(db, where="", args=()):
    cur = db.execute(
        "SELECT run_id, condition, commander, x0, y0, psi0, goal_x, goal_y, goal_psi, tolerance, "
        "outcome, time_s FROM runs " + where + " ORDER BY run_id", args)
    cols = [c[0] for c in cur.description]
    return [dict(zip(cols, row)) for row in cur.fetchall()]


def read_run_rows(db, run_id):
    """States of a run with the command that answered each (the last state may have none)."""
    # Samples are keyed by (vessel_id, run_id, step): a query without the vessel cannot use the
    # key and scans the tables, once per state for the join. The demo's runs have one vessel
    # each; a vessel's truth beside a navigation feed ("<vessel>.truth") is not the run.
    vessel = db.execute(
        "SELECT vessel_id FROM runs WHERE run_id = ? AND vessel_id NOT LIKE '%.truth' "
        "ORDER BY vessel_id LIMIT 1", (run_id,)).fetchone()
    cur = db.execute(
        "SELECT s.t, s.x, s.y, s.psi, s.u, s.v, s.r, c.rudder, c.rpm FROM states s "
        "LEFT JOIN commands c ON c.vessel_id = s.vessel_id AND c.run_id = s.run_id "
        "AND c.step = s.step "
        "WHERE s.vessel_id = ? AND s.run_id = ? ORDER BY s.step",
        (vessel[0] if vessel else "", run_id))
    rows = cur.fetchall()
    out = {k: [] for k in ("t", "x", "y", "psi_deg", "u", "v", "r_deg_s", "rudder_deg", "rpm")}
    for t, x, y, psi, u, v, r, rudder, rpm in rows:
        out["t"].append(t)
        out["x"].append(x)
        out["y"].append(y)
        out["psi_deg"].append(psi * DEG)
        out["u"].append(u)
        out["v"].append(v)
        out["r_deg_s"].append(r * DEG)
        out["rudder_deg"].append(rudder * DEG if rudder is not None else float("nan"))
        out["rpm"].append(rpm if rpm is not None else float("nan"))
    return out


def berth_box(ax, run):
    """The docking tolerance box around the berth, in chart axes (east right, north up)."""
    gx, gy, tol = run["goal_x"], run["goal_y"], run["tolerance"]
    if gx is None or gy is None or tol is None or run["goal_psi"] is None:
        # A run whose DockingGoal the log does not hold: nothing to draw, the rest still is.
        print(f"harbour report: run {run['run_id']} has no berth in the log; drawn without it",
              file=sys.stderr)
        return
    dx, dy = tol * abs(gx), tol * abs(gy)
    ax.add_patch(Rectangle((gy - dy, gx - dx), 2 * dy, 2 * dx, fill=False, ec="k", lw=1.2,
                           label=f"berth ±{tol * 100:.0f} %"))
    # Berth heading as an arrow (ψ from north towards east).
    psi = run["goal_psi"]
    ax.annotate("", xy=(gy + 6 * math.sin(psi), gx + 6 * math.cos(psi)), xytext=(gy, gx),
                arrowprops=dict(arrowstyle="->", color="k"))


def chart_axes(ax):
    ax.set_xlabel("y, east (m)")
    ax.set_ylabel("x, north (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)


def campaign_figure(db, condition, commander, path, exclude=()):
    runs = [r for r in read_runs(db, "WHERE condition = ? AND commander = ?", (condition, commander))
            if r["run_id"] not in exclude]
    if not runs:
        return None
    fig = plt.figure(figsize=(12, 6.5))
    ax = fig.add_subplot(1, 2, 1)
    axd = fig.add_subplot(2, 2, 2)
    axn = fig.add_subplot(2, 2, 4, sharex=axd)
    cmap = plt.get_cmap("viridis")
    for i, run in enumerate(runs):
        rows = read_run_rows(db, run["run_id"])
        c = cmap(i / max(1, len(runs) - 1))
        label = f"{run['psi0'] * DEG:+.0f}°" if run["psi0"] is not None else f"run {run['run_id']}"
        ax.plot(rows["y"], rows["x"], color=c, lw=1, label=label)
        axd.plot(rows["t"], rows["rudder_deg"], color=c, lw=0.8)
        axn.plot(rows["t"], rows["rpm"], color=c, lw=0.8)
    berth_box(ax, runs[0])
    chart_axes(ax)
    ax.set_title(f"{commander} campaign, {condition}: {len(runs)} runs from (0, 0)")
    ax.legend(fontsize=7, ncol=2, loc="upper left")
    axd.set_ylabel("rudder δ (°)")
    axd.grid(True, alpha=0.3)
    axn.set_ylabel("propeller (rpm)")
    axn.set_xlabel("t (s)")
    axn.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return runs


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        cols = {h: [] for h in header}
        for line in f:
            parts = line.strip().split(",")
            if len(parts) != len(header):
                continue
            for h, p in zip(header, parts):
                try:
                    cols[h].append(float(p))
                except ValueError:
                    cols[h].append(p)
    return cols


def model_forward(model, x_rows):
    """The model file's network on physical inputs (list of feature rows) → physical targets.
    Mirrors harbour::ann::model::predict: scale, hidden layers, linear output, unscale."""
    import numpy as np
    net = model["network"]
    mean_in = np.array(model["input_scaler"]["mean"])
    scale_in = np.array(model["input_scaler"]["scale"])
    mean_out = np.array(model["output_scaler"]["mean"])
    scale_out = np.array(model["output_scaler"]["scale"])
    a = ((np.array(x_rows) - mean_in) / scale_in).T
    act = net["hidden_activation"]
    layers = net["layers"]
    for i, layer in enumerate(layers):
        z = np.array(layer["weights"]) @ a + np.array(layer["bias"])[:, None]
        if i + 1 < len(layers):
            if act == "relu":
                z = np.maximum(z, 0.0)
            elif act == "tanh":
                z = np.tanh(z)
            elif act == "logistic":
                z = 1.0 / (1.0 + np.exp(-z))
        a = z
    return (a.T * scale_out + mean_out)


def validation_figure(train_dir, model_path, condition, path):
    """Predicted against target on the test split, and the loss curves (paper Fig. 10)."""
    data_path = os.path.join(train_dir, "dataset.csv")
    loss_path = os.path.join(train_dir, "loss.csv")
    if not os.path.exists(data_path) and not os.path.exists(loss_path):
        return False
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.2))
    if os.path.exists(data_path) and model_path and os.path.exists(model_path):
        with open(model_path) as f:
            model = json.load(f)
        d = read_csv(data_path)
        def column(q):
            return q["name"] if q["name"] == q["unit"] else q["name"] + "_" + q["unit"]

        names = [column(q) for q in model["features"]]
        # dataset.csv names its columns <feature>_<unit>, e.g. x_m, psi_rad.
        test = [i for i, part in enumerate(d["part"]) if part == "test"]
        if all(n in d for n in names) and test:
            x = [[d[n][i] for n in names] for i in test]
            pred = model_forward(model, x)
            targets = [column(q) for q in model["targets"]]
            for k, (ax, tname) in enumerate(zip(axes[:2], targets)):
                scale = DEG if tname.endswith("_rad") else 1.0
                unit = "°" if tname.endswith("_rad") else "rpm"
                t = [d[tname][i] * scale for i in test]
                pk = [v * scale for v in pred[:, k]]
                ax.scatter(t, pk, s=3, alpha=0.4)
                lo, hi = min(min(t), min(pk)), max(max(t), max(pk))
                ax.plot([lo, hi], [lo, hi], "k--", lw=0.8)
                ax.set_xlabel(f"target {tname.split('_')[0]} ({unit})")
                ax.set_ylabel(f"predicted ({unit})")
                ax.set_title(f"test split ({len(test)} samples), {condition}")
                ax.grid(True, alpha=0.3)
    if os.path.exists(loss_path):
        loss = read_csv(loss_path)
        ax = axes[2]
        ep = loss.get("epoch", [])
        for key, label in (("train_loss", "training loss (sklearn's loss_)"),
                           ("validation_mse", "validation MSE")):
            if key in loss and loss[key]:
                ax.semilogy(ep, loss[key], label=label)
        ax.set_xlabel("epoch")
        ax.set_ylabel("standardised")
        ax.set_title("model loss")
        ax.legend()
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def grid_figure(train_dir, condition, path):
    grid_path = os.path.join(train_dir, "grid.csv")
    if not os.path.exists(grid_path):
        return False
    g = read_csv(grid_path)
    key = "validation_mse"
    if key not in g or "activation" not in g:
        return False
    fig, ax = plt.subplots(figsize=(12, 4))
    labels = [f"{a[:4]} {int(l)}×{int(w)}" for a, l, w in zip(g["activation"], g["layers"],
                                                                g["width"])]
    colors = ["C2" if sel == 1 else ("C1" if pc == 1 else "C0")
              for sel, pc in zip(g.get("selected", [0] * len(labels)),
                                 g.get("paper_choice", [0] * len(labels)))]
    ax.bar(range(len(labels)), g[key], color=colors, label=key + " (green: selected, orange: "
           "paper's training-error choice)")
    if "train_mse" in g:
        ax.plot(range(len(labels)), g["train_mse"], "r.", label="train_mse")
    ax.set_yscale("log")
    ax.set_xticks(range(len(labels)))
    ax.set_xticklabels(labels, rotation=90, fontsize=5)
    ax.set_ylabel("MSE (standardised)")
    ax.set_title(f"grid search, {condition} (paper Fig. 9)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return True


def prediction_figure(db, case, path):
    ann = read_run_rows(db, case["run_id"])
    ref = read_run_rows(db, case["reference_run_id"]) if case.get("reference_run_id") else None
    run = read_runs(db, "WHERE run_id = ?", (case["run_id"],))[0]
    fig = plt.figure(figsize=(12, 6))
    ax = fig.add_subplot(1, 2, 1)
    if ref:
        ax.plot(ref["y"], ref["x"], "k--", lw=1, label="demonstrator (pilot)")
    ax.plot(ann["y"], ann["x"], "C3", lw=1.5, label="ANN controller")
    berth_box(ax, run)
    chart_axes(ax)
    ax.legend(loc="upper left", fontsize=8)
    verdict = "docked" if case.get("docked") else "not docked"
    # A run whose RunControl the log does not hold has no initial state: the case's own text.
    start = (f"ψ0 = {run['psi0'] * DEG:+.1f}°" if run["psi0"] is not None
             else case.get("initial_text", "an unlogged start"))
    ax.set_title(f"{case['name']}: from {start}, {verdict} "
                 f"at {(case.get('time_s') or float('nan')):.1f} s")
    specs = (("u", "u (m/s)"), ("psi_deg", "ψ (°)"), ("rudder_deg", "δ (°)"), ("rpm", "rpm"))
    for i, (k, label) in enumerate(specs):
        a = fig.add_subplot(4, 2, 2 * (i + 1))
        if ref:
            a.plot(ref["t"], ref[k], "k--", lw=0.8)
        a.plot(ann["t"], ann[k], "C3", lw=1)
        a.set_ylabel(label)
        a.grid(True, alpha=0.3)
        if i == len(specs) - 1:
            a.set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def beyond_figure(studies, path):
    """Closed-loop success over held-out random scenarios, before and after harbour improve
    (one pair of bars per study), and the docking time's median with its 10-90 % range."""
    fig, (ax, at) = plt.subplots(1, 2, figsize=(12, 4.4))
    names = [s["name"] for s in studies]
    xs = range(len(studies))
    width = 0.38
    for offset, key, colour in ((-width / 2, "before", "#bbbbbb"), (width / 2, "after", "#2a7ab0")):
        fractions = []
        for s in studies:
            r = s[key]
            total = r.get("total") or 0
            fractions.append(100.0 * r.get("docked", 0) / total if total else 0.0)
        bars = ax.bar([x + offset for x in xs], fractions, width, color=colour,
                      label="before" if key == "before" else
                      f"after {studies[0]['rounds']} rounds of harbour improve")
        for b, s in zip(bars, studies):
            r = s[key]
            ax.text(b.get_x() + b.get_width() / 2, b.get_height() + 1,
                    f"{r.get('docked', 0)}/{r.get('total', 0)}", ha="center", fontsize=9)
    ax.set_xticks(list(xs))
    ax.set_xticklabels(names, fontsize=8)
    ax.set_ylim(0, 125)
    ax.set_ylabel("docked within the tolerance box (% of held-out scenarios)")
    ax.legend(loc="upper center", ncol=2, fontsize=8)
    ax.grid(True, axis="y", alpha=0.3)
    for offset, key, colour in ((-0.1, "before", "#888888"), (0.1, "after", "#2a7ab0")):
        for x, s in zip(xs, studies):
            t = s[key].get("time_s") or {}
            if t.get("p50") is None:
                continue
            lo, mid, hi = t.get("p10", t["p50"]), t["p50"], t.get("p90", t["p50"])
            at.errorbar([x + offset], [mid], yerr=[[mid - lo], [hi - mid]], fmt="o",
                        color=colour, capsize=4)
    at.set_xticks(list(xs))
    at.set_xticklabels(names, fontsize=8)
    at.set_ylabel("time to dock (s): median, 10-90 %")
    at.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--db", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--train-dir", action="append", default=[], metavar="CONDITION=DIR")
    ap.add_argument("--model", action="append", default=[], metavar="CONDITION=FILE")
    ap.add_argument("--grid-dir", action="append", default=[], metavar="CONDITION=DIR")
    ap.add_argument("--predictions")
    ap.add_argument("--beyond", help="beyond.json of harbour demo: evaluations before and after "
                    "harbour improve")
    ap.add_argument("--title", default="harbour demo report")
    ap.add_argument("--commander", default="pilot", help="commander of the campaign runs")
    a = ap.parse_args()
    if not os.path.exists(a.db):
        fail(f"--db {a.db}: no such file")
    os.makedirs(a.out, exist_ok=True)
    db = sqlite3.connect(f"file:{a.db}?mode=ro", uri=True)
    sections = []
    cases = []
    if a.predictions:
        with open(a.predictions) as f:
            cases = json.load(f)
    reference_ids = {c["reference_run_id"] for c in cases if c.get("reference_run_id")}

    def pairs(specs, flag):
        out = {}
        for spec in specs:
            if "=" not in spec:
                fail(f"{flag} {spec}: expected CONDITION=PATH")
            k, v = spec.split("=", 1)
            out[k] = v
        return out

    models = pairs(a.model, "--model")
    grids = pairs(a.grid_dir, "--grid-dir")

    for condition in ("calm", "waves"):
        name = f"campaign_{condition}.png"
        runs = campaign_figure(db, condition, a.commander, os.path.join(a.out, name),
                               reference_ids)
        if runs:
            rows = "".join(
                f"<tr><td>{r['run_id']}</td><td>{r['psi0'] * DEG:+.1f}</td><td>{r['outcome']}</td>"
                f"<td>{(r['time_s'] or float('nan')):.1f}</td></tr>" for r in runs)
            sections.append(
                f"<h2>Campaign in {condition} (paper Table 3, Fig. {7 if condition == 'calm' else 8})</h2>"
                f"<img src='{name}'><table><tr><th>run</th><th>ψ0 (°)</th><th>outcome</th>"
                f"<th>time (s)</th></tr>{rows}</table>")

    for condition, d in pairs(a.train_dir, "--train-dir").items():
        metrics_html = ""
        mpath = os.path.join(d, "metrics.json")
        if os.path.exists(mpath):
            with open(mpath) as f:
                metrics_html = "<pre>" + html.escape(json.dumps(json.load(f), indent=2)) + "</pre>"
        v = f"validation_{condition}.png"
        g = f"grid_{condition}.png"
        parts = [f"<h2>Training, {condition}</h2>", metrics_html]
        if validation_figure(d, models.get(condition), condition, os.path.join(a.out, v)):
            parts.append(f"<img src='{v}'>")
        if condition in grids and grid_figure(grids[condition], condition, os.path.join(a.out, g)):
            parts.append(f"<h3>Grid search on the {condition} runs (paper Fig. 9)</h3>"
                         f"<img src='{g}'>")
        sections.append("".join(parts))

    if cases:
        rows = []
        imgs = []
        for i, case in enumerate(cases):
            name = f"prediction_{i + 1}.png"
            prediction_figure(db, case, os.path.join(a.out, name))
            imgs.append(f"<img src='{name}'>")
            e = case.get("error", {})
            rows.append(
                f"<tr><td>{html.escape(case['name'])}{'' if case.get('paper_case', True) else ' (beyond the paper)'}</td><td>{html.escape(case.get('initial_text', ''))}</td>"
                f"<td>{'yes' if case.get('docked') else 'no'}</td><td>{(case.get('time_s') or float('nan')):.1f}</td>"
                f"<td>{e.get('x', float('nan')):+.2f}</td><td>{e.get('y', float('nan')):+.2f}</td>"
                f"<td>{e.get('psi_deg', float('nan')):+.2f}</td></tr>")
        sections.append(
            "<h2>Predictions (paper Table 4, Fig. 11, 12)</h2><table><tr><th>case</th><th>initial</th>"
            "<th>docked</th><th>time (s)</th><th>Δx (m)</th><th>Δy (m)</th><th>Δψ (°)</th></tr>"
            + "".join(rows) + "</table>" + "".join(imgs))

    if a.beyond:
        with open(a.beyond) as f:
            studies = json.load(f)
        if studies:
            beyond_figure(studies, os.path.join(a.out, "beyond.png"))
            rows = []
            for st in studies:
                for key in ("before", "after"):
                    r = st[key]
                    t = r.get("time_s") or {}
                    med = t.get("p50")
                    rows.append(
                        f"<tr><td>{html.escape(st['name'])}</td><td>{key}</td>"
                        f"<td>{r.get('docked', 0)}/{r.get('total', 0)}</td>"
                        f"<td>{'-' if med is None else f'{med:.1f}'}</td>"
                        f"<td>{len(r.get('failures', []))}</td></tr>")
            sections.append(
                "<h2>Beyond the paper: any start, any berth</h2><p>Held-out random start states "
                "(x, y in ±10 m, ψ in ±90°, at rest) and random berths, seeds no training run "
                "used, flown by the network before and after rounds of harbour improve (the "
                "pilot labels every state the network visits, in shadow; the network is "
                "retrained on all labels so far).</p><img src='beyond.png'><table><tr><th>study"
                "</th><th>model</th><th>docked</th><th>median time (s)</th><th>failures</th>"
                "</tr>" + "".join(rows) + "</table>")

    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(a.title)}</title>"
            "<style>body{font-family:sans-serif;max-width:1250px;margin:auto}img{max-width:100%}"
            "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 8px}</style>"
            f"</head><body><h1>{html.escape(a.title)}</h1>"
            "<p>Chart view: east to the right, north up. Log: " + html.escape(os.path.basename(a.db))
            + "</p>" + "".join(sections) + "</body></html>")
    with open(os.path.join(a.out, "index.html"), "w") as f:
        f.write(page)
    print(f"report: {os.path.join(a.out, 'index.html')}")


if __name__ == "__main__":
    main()
