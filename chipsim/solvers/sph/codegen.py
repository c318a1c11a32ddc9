"""Numba kernels written once for 2D and 3D: templates expanded into real modules.

A template is the source of a module's kernels with the dimension ``D`` left open;
``load(name, text)`` writes its expansion to ``_generated/{name}.py`` (only when the text
changes, so numba's ``cache=True`` keeps the compiled code across processes) and imports it.
The expanded code is plain scalar code, unrolled over the dimension, as one writes it by hand.
Templates: ``ul_passes`` (the updated-Lagrangian passes), ``solid_passes`` (the corotated
solid's stress pass).

Template syntax (line based):

- ``{expr}``: a Python expression of ``D``, ``k``, ``l``, the helpers below and the names the
  template adds (column numbers, helpers of its own); the outermost braces delimit it, so
  f-strings inside are fine;
- a line ending in ``#@ k`` stands once per ``k < D`` (where a field does not leave it empty);
  ``#@ kl`` once per pair ``k, l < D`` (row-major); ``#@ k<=l`` once per pair ``k <= l`` (the
  upper triangle of a symmetric matrix);
  ``#@ kb`` once per ``k < D`` and ``b < D (D + 1) / 2`` (the index of such a pair);
- ``dot("a# * b#")``: ``a0 * b0 + a1 * b1 (+ a2 * b2)``, ``#`` standing for the index, summed
  left to right (the order of the hand-written sums); ``dot(lambda t: ...)`` the same with a
  term made by a function of the index;
- ``sym(k, l)``: the name suffix ``"kl"`` of a symmetric matrix stored as its upper triangle
  (``k <= l``);
- lines ``#@if COND``, ``#@else``, ``#@end``: parts that only one dimension has; ``COND`` a
  Python expression of ``D``;
- a line ``#@use NAME KEY=VALUE ...``: the template's snippet ``NAME`` (a part that two kernels
  share) at the line's indentation, with ``$KEY`` replaced by ``VALUE``.

The generated folder holds a ``.gitignore`` (``*``) of its own; where the package folder cannot
be written, the modules go to a user cache folder (``~/.cache/chipsim/generated``).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import re
import sys
import tempfile
from pathlib import Path

_REPEAT = re.compile(r"\s*#@ (k|kl|k<=l|kb)\s*$")


def context(D: int, extra: dict) -> dict:
    """The names a template's fields see: ``D``, ``dot``, ``sym`` and ``extra``."""
    def dot(term) -> str:
        """``term(0) + term(1) (+ term(2))``; a string term: ``#`` stands for the index."""
        if isinstance(term, str):
            pattern = term
            term = lambda t: pattern.replace("#", str(t))  # noqa: E731
        return " + ".join(term(t) for t in range(D))

    def sym(a: int, b: int) -> str:
        """The name suffix of entry ``(a, b)`` of a symmetric matrix (its upper triangle)."""
        return f"{min(a, b)}{max(a, b)}"

    ctx = dict(D=D, dot=dot, sym=sym)
    ctx.update(extra)
    return ctx


def _fill(line: str, ctx: dict) -> str:
    """``line`` with each outermost ``{expr}`` replaced by its value (``expr`` may hold
    f-strings with braces of their own)."""
    out = []
    depth = 0
    begin = 0
    last = 0
    for pos, ch in enumerate(line):
        if ch == "{":
            if depth == 0:
                begin = pos
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth == 0:
                out.append(line[last:begin])
                out.append(str(eval(line[begin + 1:pos], dict(ctx))))
                last = pos + 1
    if depth != 0:
        raise ValueError(f"codegen: unbalanced braces in template line {line!r}")
    out.append(line[last:])
    return "".join(out)


def _use(text: str, snippets: dict) -> str:
    """``text`` with each ``#@use NAME KEY=VALUE ...`` line replaced by the snippet ``NAME``
    (``SNIPPETS``) at that line's indentation, ``$KEY`` in it by ``VALUE``."""
    out = []
    for line in text.split("\n"):
        stripped = line.strip()
        if not stripped.startswith("#@use "):
            out.append(line)
            continue
        name, *args = stripped[6:].split()
        body = snippets[name].strip("\n")
        for arg in args:
            key, value = arg.split("=", 1)
            body = body.replace("$" + key, value)
        indent = line[:len(line) - len(line.lstrip())]
        out.extend(_use("\n".join(indent + b if b else b for b in body.split("\n")),
                        snippets).split("\n"))
    return "\n".join(out)


def expand(text: str, D: int, snippets: dict, extra: dict) -> str:
    """The template ``text`` expanded for dimension ``D`` (module docstring) with the snippets
    ``snippets`` and the names ``extra`` (column numbers, helpers) in its fields."""
    ctx = context(D, extra)
    text = _use(text, snippets)
    out = []
    keep = [True]
    for line in text.split("\n"):
        stripped = line.strip()
        if stripped.startswith("#@if "):
            keep.append(keep[-1] and bool(eval(stripped[5:], {}, {"D": D})))
            continue
        if stripped == "#@else":
            top = keep.pop()
            keep.append(keep[-1] and not top)
            continue
        if stripped == "#@end":
            keep.pop()
            continue
        if not keep[-1]:
            continue
        rep = _REPEAT.search(line)
        if rep is None:
            out.append(_fill(line, ctx))
            continue
        body = line[:rep.start()]
        kind = rep.group(1)
        if kind == "k":
            idx = [(k, 0) for k in range(D)]
        elif kind == "kl":
            idx = [(k, l) for k in range(D) for l in range(D)]
        elif kind == "kb":
            idx = [(k, b) for k in range(D) for b in range(D * (D + 1) // 2)]
        else:
            idx = [(k, l) for k in range(D) for l in range(k, D)]
        for k, l in idx:
            filled = _fill(body, dict(ctx, k=k, l=l, b=l))
            if filled.strip():                 # (a field may leave a repeat empty)
                out.append(filled)
    return "\n".join(out)


def _folders():
    yield Path(__file__).resolve().parent / "_generated"
    yield Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "chipsim" / "generated"


def _write(folder: Path, name: str, text: str) -> Path:
    """``folder/name`` with ``text``, rewritten (atomically) only when it differs: an
    unchanged file keeps its time stamp, and with it numba's cache of its functions."""
    folder.mkdir(parents=True, exist_ok=True)
    ignore = folder / ".gitignore"
    if not ignore.exists():
        ignore.write_text("*\n")
    path = folder / name
    try:
        if path.read_text() == text:
            return path
    except OSError:
        pass
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=name, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        fh.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)
    return path


def _key(stem: str, files) -> str:
    """A digest of the sources that make the module ``stem``: this file and ``files`` (the
    template's module)."""
    h = hashlib.sha1(stem.encode())
    for f in (__file__, *files):
        h.update(Path(f).read_bytes())
    return h.hexdigest()[:16]


def _current(path: Path, tag: str) -> bool:
    """``path`` exists and was made from the same sources (its second line is ``tag``)."""
    try:
        with open(path) as fh:
            fh.readline()
            return fh.readline().rstrip("\n") == tag
    except OSError:
        return False


def load(stem: str, make, files):
    """The module ``chipsim.solvers.sph._generated.{stem}``: the text ``make()`` (a template's
    expansion, a docstring line first) written to a file and imported. ``files``: the sources
    besides this module that ``make`` depends on; while they are unchanged the file is used as
    it is, without expanding the template again."""
    name = f"chipsim.solvers.sph._generated.{stem}"
    if name in sys.modules:
        return sys.modules[name]
    tag = f"# made from sources {_key(stem, files)}"
    error = None
    for folder in _folders():
        path = folder / f"{stem}.py"
        if _current(path, tag):
            break
        try:
            first, _, rest = make().partition("\n")
            path = _write(folder, f"{stem}.py", f"{first}\n{tag}\n{rest}")
            break
        except OSError as err:
            error = err
    else:
        raise OSError(f"codegen: no folder to write {stem}.py to") from error
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module
