"""What an instruction is before anything reads it: a non-empty string of at most
:data:`MAX_INSTRUCTION_CHARS` characters (surrounding whitespace dropped). The structured
reader, the embedders, the understanding layer and the cost sources all check sentences
with these two functions, so they live below every one of them.
"""

from __future__ import annotations

from typing import Sequence

from igprm.errors import InstructionError

#: Longest instruction accepted, in characters (after stripping surrounding whitespace).
#: Instructions are short sentences; MiniLM reads at most 256 tokens, about 1000 characters.
MAX_INSTRUCTION_CHARS = 1000


def check_instruction(text: object) -> str:
    """Return ``text`` without surrounding whitespace, or raise :class:`InstructionError`.

    Rejects non-strings, empty or whitespace-only text and text longer than
    :data:`MAX_INSTRUCTION_CHARS` characters.
    """
    if not isinstance(text, str):
        raise InstructionError(f"instruction must be a string, got {type(text).__name__}")
    stripped = text.strip()
    if not stripped:
        raise InstructionError("instruction is empty (or only whitespace)")
    if len(stripped) > MAX_INSTRUCTION_CHARS:
        raise InstructionError(f"instruction is {len(stripped)} characters long; "
                               f"the limit is {MAX_INSTRUCTION_CHARS}")
    return stripped


def check_instructions(texts: Sequence[str]) -> list[str]:
    """Check every text with :func:`check_instruction`; a bare string is refused.

    A single ``str`` is itself a sequence (of characters), so it is rejected with a hint
    instead of being embedded letter by letter.
    """
    if isinstance(texts, str):
        raise InstructionError("embed() takes a sequence of instructions, got a single string; "
                               "wrap it in a list or use embed_one()")
    try:
        items = list(texts)
    except TypeError:
        raise InstructionError(f"instructions must be a sequence of strings, got "
                               f"{type(texts).__name__}") from None
    checked = []
    for i, text in enumerate(items):
        try:
            checked.append(check_instruction(text))
        except InstructionError as exc:
            raise InstructionError(f"instruction {i}: {exc}") from None
    return checked
