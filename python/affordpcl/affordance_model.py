"""The affordance model a verb or a Python caller uses: a trained estimator and its descriptor.

`load_affordance_model("builtin" | path)` is the one way in: a model file
written by `affordpcl train`, or the cached JointSVM of the built-in corpus.
Either way the result is an :class:`AffordanceModel`, which knows the
descriptor its estimator was trained on and predicts the affordances of the
objects of a segmentation from their points.

Design decisions (docs/decisions.md, "The built-in model"):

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
  `RECIPE_VERSION`. Any change gives another key, so a stale model is never
  loaded; a cached file that fails to load is retrained.
* The built-in model is the default JointSVM (its class defaults: one
  definition) on a corpus small enough (6 objects per family, 10 views each)
  for a first run of well under a minute on one core.
"""

from __future__ import annotations

import hashlib
import json
import os
import warnings
from dataclasses import dataclass, field

import numpy as np

from .choices import BUILTIN  # light: the CLI offers it

__all__ = [
    "BUILTIN",
    "AffordanceModel",
    "ObjectPredictions",
    "builtin_model",
    "cached_model",
    "fit_views",
    "load_affordance_model",
]

#: Bump when `fit_views` or the built-in model's recipe changes what is trained.
RECIPE_VERSION = 5
BUILTIN_OBJECTS_PER_FAMILY = 6
BUILTIN_VIEWS_PER_OBJECT = 10
#: The descriptor of model files written before the descriptor was recorded in them.
_UNRECORDED_DESCRIPTOR = "relations"


@dataclass(frozen=True)
class ObjectPredictions:
    """Predictions for the objects of one segmentation, in its order.

    confidences : list of (T,) arrays or None
        Paper 1's confidences (eq. 6; 0 = not inferred), None for an object
        without a descriptor (too few points or surface patches).
    presence : list of (T,) arrays or None
        Presence scores (`predict_scores`): every affordance's, inferred or
        not; they rank the objects for any one affordance.
    """

    confidences: list
    presence: list

    def __len__(self) -> int:
        return len(self.confidences)


@dataclass(frozen=True)
class AffordanceModel:
    """A trained affordance estimator with what it was trained on.

    Attributes
    ----------
    estimator : fitted estimator with `predict_confidence` and `predict_scores`
        (a JointSVM as `learn.load_model` returns it).
    descriptor : str
        The `perception.DESCRIPTOR_KINDS` name of the descriptor it reads.
    metadata : dict
        The model file's JSON metadata (corpora, training info, recipe).
    path : str or None
        The file it was loaded from or cached in.
    cached : bool
        Whether it was loaded from a file (False: trained just now).
    """

    estimator: object
    descriptor: str
    metadata: dict = field(default_factory=dict)
    path: str | None = None
    cached: bool = True

    @classmethod
    def from_metadata(cls, estimator, metadata: dict, *, path=None, cached=True):
        """The model of an estimator and its file's metadata; the descriptor is the one the
        metadata records ("relations" for files written before it was recorded)."""
        from .perception import DESCRIPTOR_KINDS

        descriptor = metadata.get("descriptor", _UNRECORDED_DESCRIPTOR)
        if descriptor not in DESCRIPTOR_KINDS:
            raise ValueError(
                f"unknown descriptor {descriptor!r} in the model's metadata "
                f"(known: {', '.join(DESCRIPTOR_KINDS)})"
            )
        return cls(
            estimator, descriptor, dict(metadata), None if path is None else str(path), cached
        )

    @property
    def training(self) -> dict:
        """The training info `fit_views` recorded (views, objects, parameters)."""
        return self.metadata.get("training", {})

    def describe(self, points) -> np.ndarray | None:
        """One object's descriptor of this model's kind, computed from its points as the
        training views' were; None when the object is too small or degenerate."""
        from .perception import describe_as

        try:
            return describe_as(points, self.descriptor)
        except ValueError:  # too few points or texlets, or all on a line
            return None

    def predict_objects(self, segmentation) -> ObjectPredictions:
        """Confidences and presence scores of every object of a `perception.Segmentation`."""
        rows = [self.describe(o.points) for o in segmentation.objects]
        for k, (obj, row) in enumerate(zip(segmentation.objects, rows)):
            if row is None:
                warnings.warn(
                    f"segment {k} ({len(obj.indices)} points) cannot be described (too few "
                    f"points or surface patches for the {self.descriptor!r} descriptor): "
                    "no affordances predicted for it",
                    stacklevel=2,
                )
        described = [k for k, row in enumerate(rows) if row is not None]
        confidences, presence = [None] * len(rows), [None] * len(rows)
        if described:
            X = np.array([rows[k] for k in described], dtype=np.float64)
            for k, c, p in zip(
                described, self.estimator.predict_confidence(X), self.estimator.predict_scores(X)
            ):
                confidences[k], presence[k] = c, p
        return ObjectPredictions(confidences, presence)


def load_affordance_model(
    spec=BUILTIN, *, cache_dir=None, n_jobs: int = 1, progress: bool = True
) -> AffordanceModel:
    """A model file written by `affordpcl train` (or `learn.save_model`), or the built-in
    model for "builtin" (trained on first use with `n_jobs` and `progress`, then cached)."""
    from .learn import load_model

    if isinstance(spec, str) and spec == BUILTIN:
        return builtin_model(cache_dir=cache_dir, n_jobs=n_jobs, progress=progress)
    estimator, metadata = load_model(spec)
    return AffordanceModel.from_metadata(estimator, metadata, path=os.fspath(spec))


def corpus_fingerprint(corpus) -> str:
    """SHA-256 of a corpus's content: each object's id, category, labels and mesh (as loaded,
    so that generated meshes without a file count alike)."""
    from .corpus.view_cache import content_key

    keys = []
    for obj in sorted(corpus, key=lambda o: o.id):
        mesh = obj.load_mesh()
        keys.append(
            content_key(
                {
                    "id": obj.id,
                    "category": obj.category,
                    "affordances": np.asarray(obj.affordances).tolist(),
                },
                mesh.vertices,
                mesh.faces,
            )
        )
    return hashlib.sha256("".join(keys).encode()).hexdigest()


def fit_views(
    views,
    *,
    params: dict | None = None,
    per_affordance: int | None = None,
    select_per_affordance: int = 50,
    seed: int = 0,
    n_jobs: int = 1,
    progress: bool = True,
):
    """Train a JointSVM on a view set: (fitted model, JSON-ready training info).

    Parameters
    ----------
    views : ViewSet (.X, .Y, .groups as `corpus_views` returns).
    params : JointSVM parameters ({} for the class defaults); None selects
        degree, coef0 and nu by grouped cross-validation (`select_model`,
        DEFAULT_GRID) on a balanced draw of `select_per_affordance` views per
        affordance.
    per_affordance : None (default) fits on every view; an int fits on one
        balanced draw of that many views per affordance (paper 1's protocol).
    seed : int, default 0; seeds both draws.
    n_jobs : int, default 1; parallel jobs of the grid search.
    progress : bool, default True; the grid search's progress bar.
    """
    from .learn import JointSVM, balanced_draw, select_model

    X, Y, groups = np.asarray(views.X), np.asarray(views.Y), np.asarray(views.groups)
    if len(X) < 2:
        raise ValueError(f"training needs at least 2 views, got {len(X)}")
    info = {"n_views": len(X), "n_objects": len(set(groups.tolist()))}
    if params is None:
        pick = balanced_draw(Y, per_affordance=select_per_affordance, seed=seed)
        search = select_model(X[pick], Y[pick], groups[pick], n_jobs=n_jobs, progress=progress)
        params = {k: search.best_params_[k] for k in ("degree", "coef0", "nu")}
        info["selection"] = {
            "cv_similarity": float(search.best_score_),
            "n_views": len(pick),
            "params": params,
        }
    rows = (
        np.arange(len(X))
        if per_affordance is None
        else balanced_draw(Y, per_affordance=per_affordance, seed=seed + 1)
    )
    # By object, so that the ROC threshold's held-out folds hold out whole objects.
    model = JointSVM(**params).fit(X[rows], Y[rows], groups=groups[rows])
    info.update(
        params=model.get_params(),
        n_fit_views=len(rows),
        degree=model.degree_,
        threshold=model.threshold_,
    )
    return model, info


def builtin_fingerprint(*, seed: int, objects_per_family: int) -> str:
    """SHA-256 of what the built-in corpus is made from: the code that generates and labels
    it, the pybullet_data meshes it takes, the seed and size. The same as hashing its
    content (`corpus_fingerprint`) for a key, without generating every mesh (seconds)."""
    import glob

    import pybullet_data

    from .corpus.procedural.pybullet_objects import PYBULLET_OBJECTS

    here = os.path.dirname(os.path.abspath(__file__))
    sources = sorted(glob.glob(os.path.join(here, "corpus", "procedural", "*.py"))) + [
        os.path.join(here, "corpus", name) for name in ("affordances.py", "corpus.py", "mesh.py")
    ]
    meshes = [
        os.path.join(pybullet_data.getDataPath(), entry[0]) for entry in PYBULLET_OBJECTS.values()
    ]
    digest = hashlib.sha256(json.dumps([seed, objects_per_family]).encode())
    for path in sources + meshes:
        with open(path, "rb") as stream:
            digest.update(hashlib.sha256(stream.read()).digest())
    return digest.hexdigest()


def _recipe(corpus, view_params, params: dict, seed: int, fingerprint) -> dict:
    """Everything a cached model depends on (its cache key hashes this)."""
    from . import __version__
    from .corpus.views import VIEW_CODE_VERSION
    from .learn import JointSVM
    from .learn.persistence import FORMAT_VERSION
    from .perception import DESCRIPTOR_VERSION

    # The parameters in full, so that a change of the class defaults changes the key.
    full_params = JointSVM(**params).get_params()
    return {
        "recipe_version": RECIPE_VERSION,
        "affordpcl": __version__,
        "corpus": fingerprint or corpus_fingerprint(corpus),
        "views": view_params.to_dict(),
        "view_code_version": VIEW_CODE_VERSION,
        "descriptor_version": DESCRIPTOR_VERSION,
        "format_version": FORMAT_VERSION,
        "params": full_params,
        "seed": seed,
    }


def cached_model(
    corpus,
    *,
    name: str,
    view_params=None,
    params=None,
    cache_dir=None,
    seed: int = 0,
    n_jobs: int = 1,
    progress: bool = True,
    fingerprint: str | None = None,
) -> AffordanceModel:
    """A JointSVM trained on every sphere view of `corpus`, through the model cache.

    The file is `cache_dir/models/<name>-<key>.npz`, the key hashing the corpus
    content (`fingerprint`, default `corpus_fingerprint(corpus)`), `view_params`
    (default ViewParams()), `params` (default: the JointSVM defaults), the seed
    and the code versions (module docstring).
    """
    from .corpus.view_cache import default_cache_dir
    from .corpus.views import ViewParams, corpus_views
    from .learn import load_model, save_model

    cache_dir = os.fspath(cache_dir or default_cache_dir())
    view_params = view_params or ViewParams()
    recipe = _recipe(corpus, view_params, dict(params or {}), seed, fingerprint)
    key = hashlib.sha256(json.dumps(recipe, sort_keys=True).encode()).hexdigest()
    path = os.path.join(cache_dir, "models", f"{name}-{key[:16]}.npz")
    if os.path.isfile(path):
        try:
            return AffordanceModel.from_metadata(*load_model(path), path=path)
        except ValueError:
            pass  # corrupt or foreign file under our key: train again and replace it
    views = corpus_views(
        corpus,
        params=view_params,
        mode="sphere",
        seed=seed,
        n_jobs=n_jobs,
        cache_dir=cache_dir,
        progress=progress,
    )
    estimator, info = fit_views(views, params=dict(params or {}), seed=seed, progress=progress)
    metadata = {
        "corpora": [name],
        "descriptor": view_params.descriptor,
        "training": info,
        "recipe": recipe,
    }
    os.makedirs(os.path.dirname(path), exist_ok=True)
    partial = f"{path}.{os.getpid()}.part"
    save_model(partial, estimator, extra=metadata)
    os.replace(partial, path)  # atomic: a concurrent reader never sees half a file
    return AffordanceModel.from_metadata(estimator, metadata, path=path, cached=False)


def builtin_model(*, cache_dir=None, n_jobs: int = 1, progress: bool = True) -> AffordanceModel:
    """The default JointSVM on the built-in corpus (BUILTIN_* sizes, seed 0).

    Trained on first use and cached (`cached_model`) in `cache_dir`, default
    the view cache's ($AFFORDPCL_CACHE or ~/.cache/affordpcl).
    """
    from .corpus import builtin_corpus
    from .corpus.views import ViewParams

    corpus = builtin_corpus(seed=0, objects_per_family=BUILTIN_OBJECTS_PER_FAMILY)
    return cached_model(
        corpus,
        name=BUILTIN,
        view_params=ViewParams(n_views=BUILTIN_VIEWS_PER_OBJECT),
        params={},
        cache_dir=cache_dir,
        n_jobs=n_jobs,
        progress=progress,
        fingerprint=builtin_fingerprint(seed=0, objects_per_family=BUILTIN_OBJECTS_PER_FAMILY),
    )
