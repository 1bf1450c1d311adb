"""The validation cache's code fingerprint ignores comments, docstrings and layout, and sees
every change of the code itself. Reference: equality / inequality of normalized sources."""
from groovemorph.validation.runner import code_fingerprint, normalized_source

BASE = '''"""Module doc."""
def f(x):
    """Doc."""
    return 2 * x  # twice
'''


def test_comments_docstrings_and_layout_do_not_count():
    edited = '''"""Another module doc, longer."""

def f(x):   # a comment
    """Changed doc."""
    # note
    return 2*x
'''
    assert normalized_source(edited) == normalized_source(BASE)


def test_code_changes_count():
    assert normalized_source(BASE.replace("2 * x", "3 * x")) != normalized_source(BASE)
    assert normalized_source(BASE.replace("return 2 * x", "y = 2 * x\n    return y")) != normalized_source(BASE)
    # a function left with only its docstring still differs from one with a body
    assert normalized_source('def g():\n    """only doc"""\n') != normalized_source("def g():\n    return 1\n")


def test_fingerprint_is_a_short_stable_hash():
    a, b = code_fingerprint(), code_fingerprint()
    assert a == b and len(a) == 12 and all(c in "0123456789abcdef" for c in a)
