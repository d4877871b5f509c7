"""Instruction corpora: labelled sentences per environment, loaders and template frames.

Packaged corpora: ``load_corpus(env, "paper")`` (the paper's sizes: 132 synthetic and 90
indoor sentences) and ``load_corpus(env, "extended")`` (the default: hand-written and
template sentences). Each sentence belongs to the ``"seen"`` split (training/validation)
or the ``"unseen"`` split (only the unseen half of the test set).
"""

from __future__ import annotations

from igprm.lazy import lazy_getattr

# The corpora load on first use: the reader needs only igprm.instructions.text.
_NAMES = ("CORPORA", "ROBOT_WORDS", "SPLITS", "UNRELATED_SPLITS", "Corpus", "Sentence", "all_sentences", "corpus_stats",
          "load_corpus", "load_corpus_file", "load_instruction_file", "load_unrelated", "max_jaccard", "normalise",
          "overlap_stats", "robot_types", "token_jaccard")

__all__ = [
    "CORPORA", "ROBOT_WORDS", "SPLITS", "UNRELATED_SPLITS", "Corpus", "Sentence",
    "all_sentences", "corpus_stats", "load_corpus", "load_corpus_file", "load_instruction_file",
    "load_unrelated", "max_jaccard", "normalise", "overlap_stats", "robot_types", "token_jaccard",
]

__getattr__ = lazy_getattr(__name__, {name: "igprm.instructions.corpus" for name in _NAMES}, globals())
