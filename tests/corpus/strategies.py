"""hypothesis strategies for adversarial values and mutated documents."""

from __future__ import annotations

import math

from hypothesis import strategies as st

# Values that broke, or could break, a stage that trusted its validation.
EXTREMES = [math.inf, -math.inf, math.nan, 1e300, -1e300, 1e-300, -1e-300, 0, 0.0, -1, -0.5,
            0.5, 1, 2.5, 2**31, 2**31 - 1, -2**31, 2**63, 2**64, 10**18, 10**29, True, False,
            None, "", "x", "1e3", "0x10", "=", "= 1/0", "= 9**9**9", "= 10**10", "= log(-1)",
            "= sqrt(-1)", "= foo(1)", "= radius *", "= exp(1000)", "= integer(5, 1)",
            "= integer(0, 1e12)", "= (-8) ** 0.5", "= 'ab' * 1000000000", "= [1, 2]",
            "= " + "1+" * 400 + "1", "= " + "(" * 150 + "1" + ")" * 150, [], {}, [1, 2],
            [[[]]], {"a": 1}, {"mesh": "x"}, "\u0000", "é" * 50]

scalars = st.one_of(
    st.sampled_from(EXTREMES),
    st.floats(),
    st.integers(min_value=-10**40, max_value=10**40),
    st.text(max_size=12),
    st.booleans(),
    st.none(),
)
values = st.one_of(scalars, st.lists(scalars, max_size=3),
                   st.dictionaries(st.text(max_size=6), scalars, max_size=2))


def leaf_paths(doc, prefix=()) -> list[tuple]:
    """Every path to a value of a parsed YAML document, sections included."""
    out = []
    if isinstance(doc, dict):
        for key, value in doc.items():
            out.append((*prefix, key))
            out += leaf_paths(value, (*prefix, key))
    elif isinstance(doc, list):
        for k, value in enumerate(doc):
            out.append((*prefix, k))
            out += leaf_paths(value, (*prefix, k))
    return out


def set_path(doc, path: tuple, value):
    """A copy of ``doc`` with ``path`` set to ``value`` (``DELETE`` removes the key)."""
    import copy

    doc = copy.deepcopy(doc)
    node = doc
    for key in path[:-1]:
        node = node[key]
    if value is DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return doc


DELETE = object()


@st.composite
def mutations(draw, doc: dict, extra_keys=("unknown_key", "id", "ecology")):
    """(path, value) for one change to ``doc``: a value replaced, a key removed, or a key
    added where none belongs."""
    paths = leaf_paths(doc)
    path = draw(st.sampled_from(paths))
    how = draw(st.sampled_from(["replace", "replace", "replace", "delete", "add"]))
    if how == "delete":
        return path, DELETE
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    if how == "add" and isinstance(parent, dict):
        return (*path[:-1], draw(st.sampled_from(extra_keys))), draw(values)
    return path, draw(values)
