#!/usr/bin/env python3
"""Side-by-side: harbour's trainer and scikit-learn's MLPRegressor on the same exported dataset.

Called by compare_sklearn.sh, once per configuration, after `harbour train --export-dataset`
wrote DATA.csv (every sample with its part: train / validation / test) and the harbour model
and its metrics. Trains MLPRegressor with the same split, scalers and hyperparameters, then
prints one JSON line: seconds and test MSE of each, and harbour's test MSE recomputed here from
its model file (a check of the file format and of harbour's reported number).

Both MSEs are on the standardised targets (StandardScaler fitted on the training part), mean
over samples and both outputs, with no 1/2 and no L2 term.
"""
import argparse
import csv
import json
import sys
import time

import numpy as np
from sklearn.neural_network import MLPRegressor
from sklearn.preprocessing import StandardScaler


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    part = np.array([r[2] for r in body])
    values = np.array([[float(v) for v in r[3:]] for r in body])
    n_targets = 2
    x, y = values[:, :-n_targets], values[:, -n_targets:]
    return header, part, x, y


def harbour_predict(model, x):
    """Forward pass from the model file alone (docs/training.md): scale, layers, unscale."""
    mean = np.array(model["input_scaler"]["mean"])
    scale = np.array(model["input_scaler"]["scale"])
    a = (x - mean) / scale
    act = model["network"]["hidden_activation"]
    layers = model["network"]["layers"]
    for i, layer in enumerate(layers):
        w = np.array(layer["weights"])  # (out, in): row j holds unit j's incoming weights
        a = a @ w.T + np.array(layer["bias"])
        if i + 1 < len(layers):
            if act == "relu":
                a = np.maximum(a, 0.0)
            elif act == "tanh":
                a = np.tanh(a)
            elif act == "logistic":
                a = 1.0 / (1.0 + np.exp(-a))
    out_mean = np.array(model["output_scaler"]["mean"])
    out_scale = np.array(model["output_scaler"]["scale"])
    return a * out_scale + out_mean


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--data", required=True)
    p.add_argument("--model", required=True, help="harbour's model file for this configuration")
    p.add_argument("--layers", type=int, required=True)
    p.add_argument("--width", type=int, required=True)
    p.add_argument("--activation", required=True)
    p.add_argument("--epochs", type=int, required=True)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()

    _, part, x, y = load(args.data)
    train, test = part == "train", part == "test"
    sx = StandardScaler().fit(x[train])
    sy = StandardScaler().fit(y[train])
    xtr, ytr = sx.transform(x[train]), sy.transform(y[train])
    xte, yte = sx.transform(x[test]), sy.transform(y[test])

    # Same hyperparameters as harbour's defaults; n_iter_no_change > epochs so that sklearn runs
    # every epoch (its default would stop once the training loss stalls for 10 epochs).
    reg = MLPRegressor(hidden_layer_sizes=(args.width,) * args.layers, activation=args.activation,
                       solver="adam", alpha=1e-4, batch_size=200, learning_rate_init=1e-3,
                       max_iter=args.epochs, shuffle=True, random_state=args.seed, tol=1e-4,
                       n_iter_no_change=args.epochs + 1, early_stopping=False, beta_1=0.9,
                       beta_2=0.999, epsilon=1e-8)
    import warnings
    from sklearn.exceptions import ConvergenceWarning
    warnings.simplefilter("ignore", ConvergenceWarning)
    t0 = time.perf_counter()
    reg.fit(xtr, ytr)
    sk_seconds = time.perf_counter() - t0
    sk_test_mse = float(np.mean((reg.predict(xte) - yte) ** 2))
    sk_train_mse = float(np.mean((reg.predict(xtr) - ytr) ** 2))

    with open(args.model) as f:
        model = json.load(f)
    hb_pred = harbour_predict(model, x[test])
    hb_test_mse_here = float(np.mean((sy.transform(hb_pred) - yte) ** 2))
    m = model["metrics"]
    print(f"   {args.activation} {args.layers}x{args.width} seed {args.seed}: harbour {m['train_seconds']:7.1f} s"
          f"  sklearn {sk_seconds:7.1f} s  ({sk_seconds / m['train_seconds']:5.1f}x)"
          f"   test MSE harbour {m['test_mse']:.5f}  sklearn {sk_test_mse:.5f}"
          f"  (ratio {m['test_mse'] / sk_test_mse:.2f})", file=sys.stderr)
    print(json.dumps({
        "config": f"{args.activation} {args.layers}x{args.width}",
        "seed": args.seed,
        "epochs": args.epochs,
        "train_samples": int(train.sum()),
        "test_samples": int(test.sum()),
        "harbour_seconds": m["train_seconds"],
        "sklearn_seconds": sk_seconds,
        "harbour_test_mse": m["test_mse"],
        "harbour_test_mse_recomputed": hb_test_mse_here,
        "sklearn_test_mse": sk_test_mse,
        "harbour_train_mse": m["train_mse"],
        "sklearn_train_mse": sk_train_mse,
        "sklearn_epochs_run": int(reg.n_iter_),
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
