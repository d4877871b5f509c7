"""Build-time material for the reader's learned layer (:mod:`igprm.reading.clausemodel`): the
generated clause corpus it is trained on (:mod:`~igprm.reading.training.clause_corpus`).
Nothing here is imported when a sentence is read."""
