"""The kernel templates (``chipsim.solvers.sph.codegen``, issue 15): expansion, the generated
modules and their reuse. The kernels' numbers are tested where they are used
(``test_ul_solid``, ``test_ul_pair_once``, ``test_hourglass_viscosity``, ``test_sph_solid``)."""

from __future__ import annotations

import ast
import os
import sys

import pytest

from chipsim.solvers.sph import codegen, solid_passes, ul_kernels, ul_passes


@pytest.mark.parametrize("mod", [ul_passes, solid_passes])
@pytest.mark.parametrize("D", [2, 3])
def test_expansion_is_plain_python(mod, D):
    text = mod.source(D)
    ast.parse(text)
    body = text.split("\n", 2)[2]
    assert "#@" not in body and "$" not in body
    assert "{" not in body and "}" not in body      # every field filled
    # unrolled over the dimension: the third axis appears in 3D only
    assert ("xi2" in body) == (D == 3)


def test_repeats_and_sums():
    text = "a{k}{l} = {dot('b# * c#')}  #@ kl\nt{k}{l} = 0  #@ k<=l\nq{k}{b} = 1  #@ kb\n"
    out = codegen.expand(text, 2, {}, {})
    lines = out.splitlines()
    assert lines[:4] == ["a00 = b0 * c0 + b1 * c1", "a01 = b0 * c0 + b1 * c1",
                         "a10 = b0 * c0 + b1 * c1", "a11 = b0 * c0 + b1 * c1"]
    assert lines[4:7] == ["t00 = 0", "t01 = 0", "t11 = 0"]
    assert len(lines[7:]) == 2 * 3


def test_conditionals_and_snippets():
    text = "x = 1\n#@if D == 2\ntwo = {D}\n#@else\nthree = {D}\n#@end\n    #@use S V=y\n"
    snippets = {"S": "\n$V = {k}  #@ k\nif $V:\n    pass\n"}
    assert codegen.expand(text, 2, snippets, {}).splitlines() == [
        "x = 1", "two = 2", "    y = 0", "    y = 1", "    if y:", "        pass"]
    assert codegen.expand(text, 3, snippets, {}).splitlines()[1] == "three = 3"


def test_passes_come_from_the_generated_modules():
    for twin in (ul_kernels.pass1_2d, ul_kernels.pass1_3d, ul_kernels.pass2_2d,
                 ul_kernels.pass2_3d, ul_kernels.pass2_2d_pairs, ul_kernels.pass2_2d_gather):
        path = twin.__wrapped__.__code__.co_filename
        assert os.path.basename(path).startswith("ul_passes_") and os.path.isfile(path)


def test_reuse_and_rewrite(tmp_path, monkeypatch):
    monkeypatch.setattr(codegen, "_folders", lambda: iter([tmp_path]))
    calls = []

    def make():
        calls.append(1)
        return '"""doc"""\nVALUE = 1\n'

    src = tmp_path / "dep.py"
    src.write_text("one\n")
    m = codegen.load("t_reuse", make, [src])
    assert m.VALUE == 1 and len(calls) == 1
    assert (tmp_path / ".gitignore").read_text() == "*\n"
    stamp = os.stat(tmp_path / "t_reuse.py").st_mtime_ns
    # a new process with the same sources: the file is used as it is, not rewritten
    del sys.modules["chipsim.solvers.sph._generated.t_reuse"]
    codegen.load("t_reuse", make, [src])
    assert len(calls) == 1 and os.stat(tmp_path / "t_reuse.py").st_mtime_ns == stamp
    # a changed source: expanded and written again
    del sys.modules["chipsim.solvers.sph._generated.t_reuse"]
    src.write_text("two\n")
    codegen.load("t_reuse", make, [src])
    assert len(calls) == 2
    del sys.modules["chipsim.solvers.sph._generated.t_reuse"]


def test_unwritable_folder_falls_back(tmp_path, monkeypatch):
    blocked = tmp_path / "blocked"
    blocked.write_text("a file, not a folder")
    fallback = tmp_path / "cache"
    monkeypatch.setattr(codegen, "_folders", lambda: iter([blocked, fallback]))
    m = codegen.load("t_fallback", lambda: '"""doc"""\nVALUE = 2\n', [])
    assert m.VALUE == 2 and (fallback / "t_fallback.py").is_file()
    del sys.modules["chipsim.solvers.sph._generated.t_fallback"]
