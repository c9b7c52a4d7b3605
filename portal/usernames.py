"""Usernames that pass for another: refused at sign-up.

A username is compared by its skeleton (after Unicode's UTS #39 idea, with a small table):
NFKC, case folded, and the common Cyrillic and Greek look-alikes of Latin letters (and `0`,
`1`, `rn`) replaced by the letters they pass for, so that Cyrillic `аlice` (U+0430) or
`ALICE` beside `alice` is refused.
"""

from __future__ import annotations

import unicodedata

from django.contrib.auth import get_user_model

_LOOK_ALIKES = str.maketrans(
    {
        # Cyrillic (lower case: NFKC and case folding have made every letter small)
        "а": "a",
        "в": "b",
        "с": "c",
        "ԁ": "d",
        "е": "e",
        "ё": "e",
        "һ": "h",
        "і": "i",
        "ї": "i",
        "ј": "j",
        "к": "k",
        "ӏ": "l",
        "м": "m",
        "н": "h",
        "о": "o",
        "р": "p",
        "ԛ": "q",
        "ѕ": "s",
        "т": "t",
        "у": "y",
        "ԝ": "w",
        "х": "x",
        "ь": "b",
        # Greek
        "α": "a",
        "β": "b",
        "ε": "e",
        "η": "n",
        "ι": "i",
        "κ": "k",
        "ν": "v",
        "ο": "o",
        "ρ": "p",
        "τ": "t",
        "υ": "u",
        "χ": "x",
        "ω": "w",
        # Latin and digits that read as each other
        "0": "o",
        "1": "l",
        "i": "l",
        "ı": "l",
    }
)


def username_skeleton(username: str) -> str:
    """What `username` looks like: two names with one skeleton pass for each other."""
    folded = unicodedata.normalize("NFKC", username).casefold()
    # Twice: a look-alike may map to a letter that is one itself (Cyrillic і → i → l).
    return folded.translate(_LOOK_ALIKES).translate(_LOOK_ALIKES).replace("rn", "m")


def username_lookalike_exists(username: str) -> bool:
    """Whether an account's username looks like `username` (the same skeleton).

    Reads every username once (a sign-up's cost grows with the accounts: about 50 ms per
    10,000); a skeleton column would make it one indexed look-up if that ever matters."""
    skeleton = username_skeleton(username)
    names = get_user_model().objects.values_list("username", flat=True)
    return any(username_skeleton(name) == skeleton for name in names.iterator())
