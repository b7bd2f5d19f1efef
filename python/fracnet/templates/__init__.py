"""The prose of the generated reports, kept apart from the numbers.

Each report has one template file in this package, ``<name>.md.tmpl`` (``validation`` for
``docs/validation.md``, ``hydraulics`` for ``docs/hydraulics.md``), read through
:mod:`importlib.resources`.  A file is a sequence of named blocks: a block starts at a line

::

    <!-- block: NAME -->

and runs to the next such line; its trailing blank lines are dropped, so blocks can be set
apart in the file.  Text before the first block is a comment for the reader.  Inside a
block, ``${key}`` is a placeholder (:class:`string.Template`; ``$$`` is a dollar sign).  A
line that holds nothing but one placeholder whose value is empty is left out (a table
without rows keeps its header and no blank row).

:func:`render` fills one block from already formatted strings: the report modules compute
every number, table row and verdict, the templates hold the words around them.  A key the
block needs but is not given, a key given that the block does not use, an unknown block or
a value that is not a string raises :class:`TemplateError` naming the template, the block
and the key: a report cannot silently lose a number or a sentence.
"""

from __future__ import annotations

import functools
import re
import string
from collections.abc import Mapping
from importlib import resources

#: The line that opens a block.
BLOCK_LINE = re.compile(r"^<!-- block: ([A-Za-z0-9_]+) -->$")
#: A line that is one placeholder and nothing else.
ALONE = re.compile(r"\$\{?([_a-zA-Z][_a-zA-Z0-9]*)\}?")


class TemplateError(ValueError):
    """A template and the values given to it do not match (the message names both)."""


@functools.cache
def blocks(name: str) -> dict[str, string.Template]:
    """The blocks of template ``name`` (``<name>.md.tmpl`` of this package), by block name."""
    source = resources.files(__name__).joinpath(f"{name}.md.tmpl")
    if not source.is_file():
        raise TemplateError(f"template {name!r}: no file {name}.md.tmpl in fracnet.templates")
    out: dict[str, list[str]] = {}
    current: list[str] | None = None
    for lineno, line in enumerate(source.read_text(encoding="utf-8").splitlines(), 1):
        m = BLOCK_LINE.match(line)
        if m:
            if m.group(1) in out:
                raise TemplateError(
                    f"template {name!r}, line {lineno}: block {m.group(1)!r} defined twice"
                )
            current = out[m.group(1)] = []
        elif current is not None:
            current.append(line)
    templates = {}
    for block, lines in out.items():
        while lines and not lines[-1].strip():
            lines.pop()
        t = string.Template("\n".join(lines))
        if not t.is_valid():
            raise TemplateError(
                f"template {name!r}, block {block!r}: a '$' that is not a placeholder "
                "(write $$ for a dollar sign)"
            )
        templates[block] = t
    return templates


def placeholders(name: str, block: str) -> set[str]:
    """The keys of block ``block`` of template ``name``."""
    return set(_block(name, block).get_identifiers())


def render(name: str, block: str, values: Mapping[str, str] | None = None, **kw: str) -> str:
    """Block ``block`` of template ``name`` with every placeholder filled.

    Parameters
    ----------
    name, block
        The template (file ``<name>.md.tmpl``) and the block in it.
    values, **kw
        The formatted values, by key (``kw`` adds to ``values``); each a string.

    Returns
    -------
    str
        The block's text (lines joined by ``\\n``, no trailing newline).

    Raises
    ------
    TemplateError
        A key missing or unused, a value that is not a string, an unknown block.
    """
    t = _block(name, block)
    given = {**(values or {}), **kw}
    needed = set(t.get_identifiers())
    where = f"template {name!r}, block {block!r}"
    missing = sorted(needed - given.keys())
    if missing:
        raise TemplateError(f"{where}: no value for {', '.join(map(repr, missing))}")
    unused = sorted(given.keys() - needed)
    if unused:
        raise TemplateError(f"{where}: {', '.join(map(repr, unused))} given but not used")
    for key, value in given.items():
        if not isinstance(value, str):
            raise TemplateError(
                f"{where}: value of {key!r} is a {type(value).__name__}, not a formatted string"
            )
    lines = t.template.split("\n")
    kept = [ln for ln in lines if not ((m := ALONE.fullmatch(ln)) and given[m.group(1)] == "")]
    return string.Template("\n".join(kept)).substitute(given)


def _block(name: str, block: str) -> string.Template:
    found = blocks(name)
    if block not in found:
        raise TemplateError(f"template {name!r}: no block {block!r}")
    return found[block]
