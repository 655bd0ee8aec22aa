"""The names a user chooses among (scores, search methods), apart from the modules that
implement them, so that a command line can offer them without importing pgmpy."""

#: Structure scores (`structure.SCORES` maps each to its implementation).
SCORE_NAMES = ("bic", "aic", "bge", "bic-g", "bic-cg", "aic-cg")
#: Structure search methods.
METHODS = ("hc", "ges")
