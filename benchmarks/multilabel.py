"""Generic multi-label data: the JointSVM's defaults against the one-vs-rest polynomial SVC
(benchmarks/README.md, "Generic multi-label data").

The data of issue 11: `make_multilabel_classification(n_samples=6000, n_features=144,
n_classes=11, n_labels=3, random_state=0)`, rows L1-normalised, the first 4,000 rows to train
and the last 2,000 to test. Printed per learner: fit time (median of --repeats, one core),
micro-F1 of `predict`, micro-F1 of the inferred label sets, and the fit-time ratio against
the SVC in the same run. Learners: `JointSVM()` (every default, including the ROC threshold
from 5 held-out folds), `JointSVM(embedding="paper", degree=20, nu=0.2, threshold=0.5)`
(the previous defaults, paper 1's embedding), and
`OneVsRestClassifier(SVC(kernel="poly", degree=3, probability=True))`.

    PYTHONPATH=python .venv/bin/python benchmarks/multilabel.py [--repeats 3] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
import warnings

os.environ.setdefault("OMP_NUM_THREADS", "1")  # one core for every learner
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from sklearn.datasets import make_multilabel_classification
from sklearn.metrics import f1_score
from sklearn.multiclass import OneVsRestClassifier
from sklearn.svm import SVC

from affordpcl.learn import JointSVM


def _data():
    X, Y = make_multilabel_classification(
        n_samples=6000, n_features=144, n_classes=11, n_labels=3, random_state=0
    )
    X = X / X.sum(axis=1, keepdims=True)
    return X[:4000], Y[:4000], X[4000:], Y[4000:]


def _svc():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)  # probability=True's deprecation
        return OneVsRestClassifier(SVC(kernel="poly", degree=3, probability=True))


LEARNERS = {
    "JointSVM()": JointSVM,
    "JointSVM, previous defaults (paper embedding, degree 20, nu 0.2, threshold 0.5)": lambda: (
        JointSVM(embedding="paper", degree=20.0, nu=0.2, threshold=0.5)
    ),
    "OvR SVC(poly 3, probability=True)": _svc,
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args(argv)
    X_train, Y_train, X_test, Y_test = _data()
    rows = {}
    for name, make in LEARNERS.items():
        times = []
        for _ in range(args.repeats if "SVC" not in name else 1):
            model = make()
            start = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", FutureWarning)
                model.fit(X_train, Y_train)
            times.append(time.perf_counter() - start)
        predicted = model.predict(X_test)
        inferred = model.predict_inferred(X_test) if hasattr(model, "predict_inferred") else None
        rows[name] = {
            "fit_s": statistics.median(times),
            "micro_f1_predict": float(f1_score(Y_test, predicted, average="micro")),
            "micro_f1_inferred": None
            if inferred is None
            else float(f1_score(Y_test, inferred, average="micro")),
            "threshold": getattr(model, "threshold_", None),
            "degree": getattr(model, "degree_", None),
        }
        print(f"{name}: {json.dumps(rows[name])}", flush=True)
    svc = rows["OvR SVC(poly 3, probability=True)"]["fit_s"]
    for name, row in rows.items():
        row["svc_time_ratio"] = svc / row["fit_s"]
        print(f"{name}: fit {row['fit_s']:.2f} s, {row['svc_time_ratio']:.1f}x faster than the SVC")
    if args.json:
        with open(args.json, "w") as stream:
            json.dump(rows, stream, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
