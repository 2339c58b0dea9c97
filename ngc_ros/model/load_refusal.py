"""Why ``torch.load(weights_only=True)`` refused a file, said without torch's advice.

Torch's refusal tells the reader how to load the file anyway: re-run with
``weights_only=False``, or allow-list the global. For a checkpoint handed to a robot
that is instructions for running an attacker's code, so the package never passes the
text on. A file that references a global (a class, a function: something that can
run code) is refused as unsafe, naming it; one whose bytes the safe unpickler cannot
read at all (no pickle, random bytes) is called unreadable, naming the refused opcode.
"""
from __future__ import annotations

import pickle
import re

# 'Unsupported global: GLOBAL io.open ...' or 'Trying to load unsupported GLOBAL posix.system ...'
_GLOBAL = re.compile(r'unsupported (?:global: )?GLOBAL (\S+)', re.IGNORECASE)
_DETAIL = re.compile(r'WeightsUnpickler error:\s*(.*?)\s*(?:\. Please|Check the documentation|$)',
                     re.DOTALL)


def unpickling_failure(error: pickle.UnpicklingError) -> str:
    """One sentence on why the file was refused, and no way to load it anyway."""
    text = str(error)
    found = _GLOBAL.search(text)
    if found is not None:
        return (f'refused as unsafe: it references the global {found[1]}, which is no tensor '
                'or plain data and could run code when loaded; the file was not loaded')
    detail = _DETAIL.search(text)
    what = detail[1].strip().rstrip('.') if detail is not None and detail[1].strip() else \
        'not a pickle of tensors and plain data'
    return f'not a readable torch checkpoint ({what})'
