"""Training JointSVMs from view sets, and the built-in model the demo uses.

Design decisions:

* `fit_views` is the one training recipe (`affordpcl train` and the built-in
  model): optional hyper-parameter selection by cross-validation grouped by
  object (`select_model`) on a balanced draw of the views, because a grid of
  140 settings x 5 folds on every view would take far longer than the final
  fit; then one fit on all views (or a balanced draw, paper 1's protocol).
* The built-in model is trained on first use and cached as a model file
  (`learn.persistence`: .npz + JSON, never pickle) in the cache directory,
  named by a key that hashes everything it depends on: the built-in corpus's
  content (its meshes), the view parameters, the view-code, descriptor and
  model-format versions, the package version, the JointSVM parameters and
  `RECIPE_VERSION`. Any change gives another key, so a
  stale model is never loaded; a cached file that fails to load is retrained.
* The built-in model's size (6 objects per family, 10 views each: 1550 views)
  keeps the first demo run to about 20-30 s on one core (the views are then
  cached too); its hyper-parameters were selected once (BUILTIN_PARAMS) rather
  than searched on every first run.
"""
from __future__ import annotations

import hashlib
import json
import os

import numpy as np

BUILTIN = "builtin"
#: Bump when `fit_views` or the built-in model's recipe changes what is trained.
RECIPE_VERSION = 3
BUILTIN_OBJECTS_PER_FAMILY = 6
BUILTIN_VIEWS_PER_OBJECT = 10
#: Calibration: leave-one-object-out on the built-in corpus (every third object, 10 views
#: each, 2 balanced runs; mean S): per-affordance beats scalar at every degree (degree 5:
#: 0.813 vs 0.756; 12: 0.864 vs 0.817; 20: 0.872 vs 0.829). Degree: 20, the best there, and
#: on the convexity-split descriptor it also ranks each affordance best on the shared
#: scanned corpus (mean per-affordance AUC of the presence scores, 3 balanced runs: degree
#: 5 / 12 / 20 / 30: 0.78 / 0.81 / 0.84 / 0.84), at some cost in S (0.89 / 0.85 / 0.81 /
#: 0.78), which stays far above the 0.6 target while the AUC is below its 0.9.
BUILTIN_PARAMS = {"degree": 20.0, "coef0": 0.0, "nu": 0.2, "calibration": "per_affordance"}


def corpus_fingerprint(corpus) -> str:
    """SHA-256 of a corpus's content: each object's id, category, labels and mesh (as loaded,
    so that generated meshes without a file count alike)."""
    from .corpus.view_cache import content_key

    keys = []
    for obj in sorted(corpus, key=lambda o: o.id):
        mesh = obj.load_mesh()
        keys.append(content_key({"id": obj.id, "category": obj.category,
                                 "affordances": np.asarray(obj.affordances).tolist()},
                                mesh.vertices, mesh.faces))
    return hashlib.sha256("".join(keys).encode()).hexdigest()


def fit_views(views, *, params: dict | None = None, per_affordance: int | None = None,
              select_per_affordance: int = 50, seed: int = 0, n_jobs: int = 1,
              progress: bool = True):
    """Train a JointSVM on a view set: (fitted model, JSON-ready training info).

    Parameters
    ----------
    views : view set (.X, .Y, .groups as `corpus_views` returns).
    params : JointSVM parameters; None selects degree, coef0 and nu by grouped
        cross-validation (`select_model`, DEFAULT_GRID) on a balanced draw of
        `select_per_affordance` views per affordance.
    per_affordance : None (default) fits on every view; an int fits on one
        balanced draw of that many views per affordance (paper 1's protocol).
    seed : int, default 0; seeds both draws.
    n_jobs : int, default 1; parallel jobs of the grid search.
    progress : bool, default True; the grid search's progress bar.
    """
    from .evaluate import balanced_draw
    from .learn import JointSVM, select_model

    X, Y, groups = np.asarray(views.X), np.asarray(views.Y), np.asarray(views.groups)
    if len(X) < 2:
        raise ValueError(f"training needs at least 2 views, got {len(X)}")
    info = {"n_views": int(len(X)), "n_objects": int(len(set(groups.tolist())))}
    if params is None:
        pick = balanced_draw(Y, per_affordance=select_per_affordance, seed=seed)
        search = select_model(X[pick], Y[pick], groups[pick], n_jobs=n_jobs, progress=progress)
        params = {k: search.best_params_[k] for k in ("degree", "coef0", "nu")}
        info["selection"] = {"cv_similarity": float(search.best_score_),
                             "n_views": int(len(pick)), "params": params}
    rows = np.arange(len(X)) if per_affordance is None else \
        balanced_draw(Y, per_affordance=per_affordance, seed=seed + 1)
    model = JointSVM(**params).fit(X[rows], Y[rows])
    info.update(params=params, n_fit_views=int(len(rows)))
    return model, info


def cached_model(corpus, *, name: str, view_params=None, params=None, cache_dir=None,
                 seed: int = 0, n_jobs: int = 1, progress: bool = True):
    """A JointSVM trained on every sphere view of `corpus`, through the model cache.

    The file is `cache_dir/models/<name>-<key>.npz`, the key hashing the corpus
    content, `view_params` (default ViewParams()), `params` (default JointSVM
    defaults), the seed and the code versions (module docstring). Returns
    (model, extra); `extra["cached"]` says whether it was loaded.
    """
    from . import __version__
    from .corpus.view_cache import default_cache_dir
    from .corpus.views import VIEW_CODE_VERSION, ViewParams, corpus_views
    from .learn import load_model, save_model
    from .learn.persistence import FORMAT_VERSION
    from .perception import DESCRIPTOR_VERSION

    cache_dir = os.fspath(cache_dir or default_cache_dir())
    view_params = view_params or ViewParams()
    params = dict(params or {})
    recipe = {"recipe_version": RECIPE_VERSION, "affordpcl": __version__,
              "corpus": corpus_fingerprint(corpus), "views": view_params.to_dict(),
              "view_code_version": VIEW_CODE_VERSION, "descriptor_version": DESCRIPTOR_VERSION,
              "format_version": FORMAT_VERSION, "params": params, "seed": seed}
    key = hashlib.sha256(json.dumps(recipe, sort_keys=True).encode()).hexdigest()
    path = os.path.join(cache_dir, "models", f"{name}-{key[:16]}.npz")
    if os.path.isfile(path):
        try:
            model, extra = load_model(path)
            return model, {**extra, "cached": True, "path": path}
        except ValueError:
            pass  # corrupt or foreign file under our key: train again and replace it
    views = corpus_views(corpus, params=view_params, mode="sphere", seed=seed, n_jobs=n_jobs,
                         cache_dir=cache_dir, progress=progress)
    model, info = fit_views(views, params=params, seed=seed, progress=progress)
    extra = {"corpora": [name], "descriptor": view_params.descriptor, "training": info,
             "recipe": recipe}
    os.makedirs(os.path.dirname(path), exist_ok=True)
    partial = f"{path}.{os.getpid()}.part"
    save_model(partial, model, extra=extra)
    os.replace(partial, path)     # atomic: a concurrent reader never sees half a file
    return model, {**extra, "cached": False, "path": path}


def builtin_model(*, cache_dir=None, n_jobs: int = 1, progress: bool = True):
    """The JointSVM of the built-in corpus (BUILTIN_* settings, seed 0): (model, extra).

    Trained on first use (about a minute on one core) and cached (`cached_model`)
    in `cache_dir`, default the view cache's ($AFFORDPCL_CACHE or ~/.cache/affordpcl).
    """
    from .corpus import builtin_corpus
    from .corpus.views import ViewParams

    corpus = builtin_corpus(seed=0, objects_per_family=BUILTIN_OBJECTS_PER_FAMILY)
    return cached_model(corpus, name=BUILTIN, view_params=ViewParams(
        n_views=BUILTIN_VIEWS_PER_OBJECT), params=BUILTIN_PARAMS, cache_dir=cache_dir,
        n_jobs=n_jobs, progress=progress)
