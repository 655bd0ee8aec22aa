"""Object corpora: labelled meshes on disk (docs: ARCHITECTURE.md, "Object corpus on disk")."""
from .affordances import AFFORDANCES, encode_affordances
from .corpus import Corpus, CorpusObject, load_corpus
from .mesh import Mesh, read_mesh

__all__ = ["AFFORDANCES", "Corpus", "CorpusObject", "Mesh", "encode_affordances", "load_corpus",
           "read_mesh"]
