"""The names and defaults a user chooses among, apart from the modules that use them, so that
the command line builds its parsers (`affordpcl --help`, a refused argument) without importing
numpy or the C++ core; those modules import them from here (as `bayes.choices` does for pgmpy).
Only literals: importing this module must stay free."""

#: The descriptors a model can be trained on, by name, and their lengths.
DESCRIPTOR_KINDS = {"relations": 144, "relations_convexity": 288, "esf": 640}
#: The descriptor views and models use unless told otherwise. The convexity split
#: tells a ball seen from outside from a bowl seen from inside, and lifted the mean
#: per-affordance AUC of the built-in -> real-mesh transfer at an unchanged S
#: (docs/decisions.md, "The default descriptor is the convexity-split histogram
#: (288-D)"; benchmarks/README.md, "Transfer to real meshes").
DEFAULT_DESCRIPTOR = "relations_convexity"

#: The model name that stands for the built-in model (`affordance_model.load_affordance_model`).
BUILTIN = "builtin"

#: The task of the main job (`kitchen_job`): its scene lacks a bowl.
KITCHEN_TASK = "cube-into-bowl"

#: What the raw label values of a labelled data set mean (`evaluate.segmentation`; here, not
#: in `affordpcl.evaluate`, whose package imports numpy).
TRUTH_CONVENTIONS = {
    "mosd": "0: no depth (not scored); 1-9: the table; 10k + j: part j of object k - 1",
    "plain": "0: unlabelled or background; every other value: one part",
}
