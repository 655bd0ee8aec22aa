"""Hill climbing gives the same graph in separate processes, whatever PYTHONHASHSEED is.

pgmpy's search broke ties between equally scored moves through Python set order
(docs/algorithms.md section 13.9 item 3), so its graphs changed with the hash seed; ours
breaks them in a fixed order (affordpcl.bayes.search). The data are the known discrete
network's samples, without tiers, where ties are many.
"""

import json
import os
import subprocess
import sys

SCRIPT = """
import json, sys, warnings
warnings.simplefilter("ignore")
sys.path.insert(0, {tests!r})
from bayes_networks import discrete_sample
from affordpcl.bayes import learn_structure
# no tiers: ties likely
s = learn_structure(discrete_sample(1000, seed=2), score="aic", restarts=3)
print(json.dumps(s.edges))
"""


def _learn_in_subprocess(hash_seed: str):
    import affordpcl

    here = os.path.dirname(os.path.abspath(__file__))
    # The child imports the same affordpcl as this process: the installed one under
    # `make test`, the source tree in a development run.
    package_root = os.path.dirname(os.path.dirname(os.path.abspath(affordpcl.__file__)))
    env = dict(
        os.environ,
        PYTHONHASHSEED=hash_seed,
        PYTHONPATH=os.pathsep.join([package_root, os.environ.get("PYTHONPATH", "")]),
    )
    out = subprocess.run(
        [sys.executable, "-c", SCRIPT.format(tests=here)],
        env=env,
        check=True,
        capture_output=True,
        text=True,
        timeout=120,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_learning_does_not_depend_on_the_hash_seed():
    first, second = _learn_in_subprocess("0"), _learn_in_subprocess("1")
    assert first == second and len(first) > 5
