"""Proof reports: PDF and Markdown contents, figures, reproducibility, freshness of reports/."""

from __future__ import annotations

import functools
import importlib.util
import io
import json
import math
import re
from pathlib import Path

import pypdf
import pytest
import typst
from markdown_it import MarkdownIt

from encapverify import params as P
from encapverify.checker import check_params
from encapverify.cli import main
from encapverify.reporting import (
    derivcache,
    figures_dir,
    load_source,
    markdown,
    meaning,
    model,
    regen,
    texmath,
    typstdoc,
    write,
    write_markdown,
    write_pdf,
)
from encapverify.reporting.model import Options

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
REFERENCE = EXAMPLES / "reference.toml"
VIOLATED = EXAMPLES / "broken" / "deadlock-d-max.toml"


@functools.lru_cache(maxsize=8)
def page_texts(path: Path) -> tuple[str, ...]:
    return tuple(page.extract_text() for page in pypdf.PdfReader(path).pages)


def pdf_text(path: Path) -> str:
    return "\n".join(page_texts(path))


def small_file(tmp_path: Path) -> Path:
    """The reference design with a short simulation on the numpy kernel."""
    text = REFERENCE.read_text().replace("steps = 3000", "steps = 120").replace("episodes = 100", "episodes = 3")
    p = tmp_path / "small.toml"
    p.write_text(text + '\n[controller]\nkernel = "numpy"\n')
    return p


def render_both(src: Path, out_dir: Path, stem: str, options: Options | None = None) -> tuple[Path, Path]:
    """One report model written as Markdown and as PDF, as reports/ is."""
    prm, data = load_source(src)
    md = out_dir / f"{stem}.md"
    rep = model.build(prm, data, figures_dir(md), options or Options())
    write_markdown(rep, md)
    write_pdf(rep, figures_dir(md), out_dir / f"{stem}.pdf")
    return md, out_dir / f"{stem}.pdf"


@pytest.fixture(scope="module")
def reference_files(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    return render_both(REFERENCE, tmp_path_factory.mktemp("ref"), "reference")


@pytest.fixture(scope="module")
def violated_files(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    return render_both(VIOLATED, tmp_path_factory.mktemp("bad"), "violated")


@pytest.fixture(scope="module")
def reference_pdf(reference_files: tuple[Path, Path]) -> Path:
    return reference_files[1]


@pytest.fixture(scope="module")
def violated_pdf(violated_files: tuple[Path, Path]) -> Path:
    return violated_files[1]


# --------------------------------------------------------------------------------------
# LaTeX to Typst


@pytest.mark.parametrize(("latex", "expected"), [
    (r"\frac{a}{b}", "frac(a, b)"),
    (r"\sqrt{x^{2} + 1}", "sqrt(x^2 + 1)"),
    (r"\sqrt[3]{x}", "root(3, x)"),
    (r"r_{r}^{2}", "r_r^2"),
    (r"d_{max} + d_{\max}", 'd_"max" + d_(max)'),
    (r"r_r^{\text{safe}}", 'r_r^("safe")'),
    (r"\cos{\left(\frac{\pi}{p} \right)}", "cos ( frac(pi, p) )"),
    (r"\sin^{2}{\left(\alpha \right)}", "sin^2 ( alpha )"),
    (r"\operatorname{acos}{\left(x \right)}", "arccos ( x )"),
    (r"\operatorname{dist}(a)", 'op("dist") ( a )'),
    (r"a \geq b \wedge c \Rightarrow d \Leftrightarrow e", "a ≥ b ∧ c ⇒ d ⇔ e"),
    (r"\left\{a, b\right\}", "{ a , b }"),
    (r"x^{-1}", "x^(- 1)"),
    (r"ab", "a b"),
    (r"\lVert c_g - c_{g'} \rVert", "norm(c_g - c_(g '))"),
    (r"\cos 40^{\circ}", "cos 40°"),
    (r"\frac{(a, b)}{2}", "frac(( a , b ), 2)"),
    (r"\frac{a, b}{2}", "frac(a \\, b, 2)"),
    (r"\text{a \_ b}", '"a _ b"'),
])
def test_latex_to_typst(latex: str, expected: str) -> None:
    assert texmath.to_typst(latex) == expected


@pytest.mark.parametrize("latex", [r"\unknowncommand{x}", r"a}", r"\frac{a}", r"a & b"])
def test_unsupported_latex_is_refused(latex: str) -> None:
    with pytest.raises(texmath.UnsupportedLatex):
        texmath.to_typst(latex)


def test_text_only_formulas_and_inline_math() -> None:
    assert texmath.text_of(r"\text{B\_s > 0}") == "B_s > 0"
    assert texmath.text_of(r"\text{a} + \text{b}") is None
    assert texmath.split_math("the $x$ and $y^2$") == [(False, "the "), (True, "x"), (False, " and "), (True, "y^2")]


def test_every_cached_formula_typesets(tmp_path: Path) -> None:
    """Each derivation step, result and derived quantity of two examples compiles as Typst math."""
    formulas = [s.latex for d in derivcache.load() for s in d.steps] + [x for d in derivcache.load() for _, x in d.results]
    laws = REFERENCE.read_text().replace(
        'signal = { law = "inverse_square", strength = 1.0 }',
        'signal = { law = "expression", expr = "strength*(beta-d)^3 + exp(-d)*log(2) - exp(-beta)*log(2)", strength = 2.0 }', 1)
    laws = laws.replace('signal = { law = "inverse_square" }', 'signal = { law = "exponential", scale = 0.7 }', 1)
    laws = laws.replace('signal = { law = "inverse_square" }', 'signal = { law = "linear", strength = 3.0 }', 1)
    assert laws.count("inverse_square") == 0
    (tmp_path / "laws.toml").write_text(laws)
    for f in (REFERENCE, EXAMPLES / "asymmetric.toml", tmp_path / "laws.toml"):
        prm = P.load(f)
        rows, _ = model.quantity_rows(prm, check_params(prm).derived, 10.0)
        formulas += [r.closed for r in rows] + [r.symbol for r in rows if r.symbol]
    assert len(formulas) > 100
    body = "\n\n".join(typstdoc.math(f, block=True) for f in formulas)
    src = tmp_path / "all.typ"
    src.write_text("#set document(date: none)\n#set page(width: 40cm, height: auto)\n" + typstdoc.FIT + body)
    pdf = typst.compile(str(src), ignore_system_fonts=True)
    assert pdf.startswith(b"%PDF")


# --------------------------------------------------------------------------------------
# Escaping: text survives both renderers literally

TRICKY = "a*b_c #d $e$ [f] <g> @h ~i // j -- k = l + m \\o 'p' {q} `r` |s| !t"


def test_typst_escape_keeps_text_literal(tmp_path: Path) -> None:
    src = tmp_path / "esc.typ"
    src.write_text("#set document(date: none)\n" + typstdoc.esc(TRICKY) + "\n")
    text = pdf_text_bytes(typst.compile(str(src), ignore_system_fonts=True))
    assert " ".join(text.split()) == TRICKY


def pdf_text_bytes(data: bytes) -> str:
    return "\n".join(p.extract_text() for p in pypdf.PdfReader(io.BytesIO(data)).pages)


def test_markdown_escape_keeps_text_literal() -> None:
    md = MarkdownIt("commonmark").enable("table")
    tokens = md.parseInline(markdown.esc(TRICKY))
    text = "".join(t.content for t in tokens[0].children or [] if t.type == "text")
    assert text == TRICKY
    # and inside a table cell
    html = md.render("| a |\n|---|\n| " + markdown.esc(TRICKY) + " |\n")
    assert html.count("<td>") == 1


def test_slug_matches_heading_anchors() -> None:
    assert markdown.slug("Eq. 17: The step bound d_max") == "eq-17-the-step-bound-d_max"
    assert markdown.slug("Lemma V.2 (1): Influence distance of a source") == "lemma-v2-1-influence-distance-of-a-source"


# --------------------------------------------------------------------------------------
# PDF


DETAIL = ("Condition:", "With this file", "Bound derived in", "robot.radius", "Every number is the exact decimal",
          "verified by")
"""Text that only the detail of a report has."""


def test_pdf_first_page_is_the_whole_summary(reference_pdf: Path, violated_pdf: Path) -> None:
    """Page 1 holds both verdicts, every premise with its verdict and margin, what to change and the
    summary's end marker, and nothing of the detail, which starts on page 2."""
    for source, pdf in ((REFERENCE, reference_pdf), (VIOLATED, violated_pdf)):
        result = check_params(P.load(source))
        pages = page_texts(pdf)
        first = pages[0]
        lines = first.splitlines()
        verdicts = dict(result.verdicts)
        assert f"The paper's premises {verdicts['paper']}" in lines
        assert f"The corrected theory {verdicts['corrected']}" in lines
        for c in (*result.checks, *result.audit, *result.corrected):
            rows = [ln for ln in lines if ln.startswith(c.id + " ")]
            assert rows, f"{c.id} missing from the first page of {pdf.name}"
            assert rows[0].split()[1:] == [str(c.verdict), model._margin_text(c.margin)], (c.id, rows[0])
        assert "What to change" in first and "Where the detail is:" in first
        assert lines[-2:] == ["End of summary. The detail follows from page 2.", f"1 / {len(pages)}"]
        for text in DETAIL:
            assert text not in first, text
        assert re.search(r"^1 Parameters$", pages[1], re.M)
        assert "End of summary." not in "".join(pages[1:])


def test_pdf_shows_every_design_figure(reference_pdf: Path, tmp_path: Path) -> None:
    """The PDF embeds one image per design figure of the model and captions each (a report without
    its figures section fails here, whatever the committed meaning says)."""
    rep = model.build(P.load(REFERENCE), REFERENCE.read_bytes(), tmp_path, Options())
    if importlib.util.find_spec("encapverify.plots") is None:
        pytest.fail("the design plots module is part of the package")
    assert len(rep.figures) >= 3
    reader = pypdf.PdfReader(reference_pdf)
    embedded = sum(len(page.images) for page in reader.pages)
    assert embedded >= len(rep.figures)
    flat = " ".join(pdf_text(reference_pdf).split())
    for f in rep.figures:
        prose = [" ".join(t.split()) for is_math, t in texmath.split_math(f.caption or f.title) if not is_math]
        assert [t for t in prose if len(t) > 12], f.caption
        for t in prose:
            assert t.strip() in flat, t


def test_pdf_leads_violated_file_with_what_to_change(violated_pdf: Path) -> None:
    first = page_texts(violated_pdf)[0]
    result = check_params(P.load(VIOLATED))
    bad = [c for c in result.checks if str(c.verdict) == "violated"]
    assert bad
    section = first[first.index("What to change"): first.index("For the corrected theory:")]
    flat = " ".join(section.split())
    assert flat.startswith("What to change For the paper’s guarantees: 1. ")
    for c in bad:
        assert f"{c.id} (violated): " in flat
        assert c.repair is not None and " ".join(c.repair.split())[:40] in flat
    for c in result.checks:
        if str(c.verdict) == "holds":
            assert c.id not in flat


def test_pdf_of_a_design_that_holds_has_no_repairs(reference_pdf: Path) -> None:
    first = page_texts(reference_pdf)[0]
    assert "For the paper’s guarantees: nothing; every premise of the paper holds." in first
    text = pdf_text(reference_pdf)
    assert re.findall(r"^\d+ ([A-Z][\w ()]+)$", text, re.M)[:4] == [
        "Parameters", "Derived quantities", "Checks", "Corrected premises (beyond the paper)"]


# --------------------------------------------------------------------------------------
# Markdown


def images(md_path: Path) -> list[Path]:
    return [md_path.parent / m for m in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md_path.read_text())]


def test_markdown_images_exist_beside_it(tmp_path: Path) -> None:
    out = tmp_path / "r.md"
    write(small_file(tmp_path), out, Options(simulate=2))
    imgs = images(out)
    assert imgs, "the simulated report shows a trajectory"
    for img in imgs:
        assert img.parent == tmp_path / "r_files"
        assert img.read_bytes().startswith(b"\x89PNG")
    if importlib.util.find_spec("encapverify.plots") is not None:
        assert len(imgs) >= 4
    else:
        assert "Design plots not available" in out.read_text()


def test_markdown_sections_and_math(reference_files: tuple[Path, Path]) -> None:
    text = reference_files[0].read_text()
    headings = re.findall(r"^## (.+)$", text, re.M)
    assert headings[:7] == ["Summary", "Parameters", "Derived quantities", "Checks",
                            "Corrected premises (beyond the paper)", "Proof obligations", "Design plots"]
    assert headings[-2:] == ["Derivations", "Reproducibility"]
    summary = text.split("\n## Summary\n", 1)[1].split("\n## ", 1)[0]
    assert summary.rstrip().endswith("*End of summary.*\n\n---")
    # every check has its own section; every derivation link points at a heading
    result = check_params(P.load(REFERENCE))
    for c in result.checks:
        assert f"### `{c.id}`: {c.verdict}" in text
    anchors = {markdown.slug(h) for h in re.findall(r"^#+ (.+)$", text, re.M)}
    links = re.findall(r"\]\(#([^)]+)\)", text)
    assert links and set(links) <= anchors
    assert "```math" in text and "$`" in text
    # the parameter file's hash is in the footer
    import hashlib

    assert hashlib.sha256(REFERENCE.read_bytes()).hexdigest() in text


def test_corrected_premises_section_in_both_formats(reference_files: tuple[Path, Path]) -> None:
    """The audit's corrected Lemma V.5 (2) bound, computed here from obligation v5.annulus.exact, is violated
    by the reference design; the section lists every audit check and leaves the paper verdict alone."""
    prm = P.load(REFERENCE)
    result = check_params(prm)
    r_r, d_max, r_gs = (float(x) for x in (prm.robot.radius, prm.robot.d_max, prm.targets[0].r_safe))
    bound = r_r + 2 * d_max + math.sqrt(r_gs**2 + r_r**2 - 2 * r_r * r_gs * math.cos(math.pi / 8))
    assert f"{bound:.5f}" == "2.18992"
    assert {c.id for c in result.audit} == {"audit.liveness.annulus.t1", "audit.liveness.capacity.t1"}
    assert str(result.verdict) == "holds"

    md, pdf = reference_files
    text = md.read_text()
    section = text.split("\n## Corrected premises (beyond the paper)\n", 1)[1].split("\n## ", 1)[0]
    summary = text.split("\n## Summary\n", 1)[1].split("\n## ", 1)[0]
    changes = summary.split("For the corrected theory:", 1)[1].split("**Where the detail is:**", 1)[0]
    assert text.startswith("# Proof report: reference\n\n## Summary\n")
    assert f"| the paper's premises (the verdict of this report) | **{result.verdict}** |" in summary
    assert "do not count towards the verdict" in section
    for c in result.audit:
        sub = section.split(f"### `{c.id}`: {c.verdict}\n", 1)[1].split("\n### ", 1)[0]
        assert f"margin {markdown.esc(model._margin_text(c.margin))}" in sub
        # the comparison is shown once, typeset; its plain-notation message is not repeated
        assert "With this file's values: $`" in sub and markdown.esc(c.message) not in sub
        assert (c.repair is None) == ("Repair (beyond the paper)" not in sub)
        assert f"[`{c.id}`](#{markdown.slug(f'`{c.id}`: {c.verdict}')})" in summary
        assert (f"`{c.id}`" in changes) == (str(c.verdict) == "violated")
    ann = section.split("### `audit.liveness.annulus.t1`: violated\n", 1)[1].split("\n### ", 1)[0]
    assert f"{bound:.5f} > {float(prm.targets[0].r_encap):g} = r_g^{{\\text{{encap}}}}" in ann
    assert "A robot avoiding the target can step out of the annulus." in ann
    assert "[`v5.annulus`](#lemma-v5-" in ann and "[`v5.annulus.exact`](#lemma-v5-" in ann
    anchors = {markdown.slug(h) for h in re.findall(r"^#+ (.+)$", text, re.M)}
    assert set(re.findall(r"\]\(#([^)]+)\)", section)) <= anchors
    assert set(re.findall(r"\]\(#([^)]+)\)", summary)) <= anchors

    flat = " ".join(pdf_text(pdf).split())
    assert f"The paper's premises {result.verdict}" in flat
    assert "Corrected premises (beyond the paper)" in flat
    assert "audit.liveness.annulus.t1: violated" in flat and "audit.liveness.capacity.t1: holds" in flat
    assert "must be >= 2.18992" in flat and "v5.annulus.exact (proved" in flat and "eq18.inner (proved" in flat


def test_markdown_leads_violated_file_with_what_to_change(violated_files: tuple[Path, Path]) -> None:
    text = violated_files[0].read_text()
    assert re.findall(r"^## (.+)$", text, re.M)[0] == "Summary"
    section = text.split("**What to change**", 1)[1].split("For the corrected theory:", 1)[0]
    result = check_params(P.load(VIOLATED))
    for c in result.checks:
        assert (f"`{c.id}`" in section) == (str(c.verdict) != "holds")
        if c.repair:
            assert markdown.esc(c.repair) in section


def test_report_values_match_an_independent_computation(tmp_path: Path) -> None:
    """Eq. 17 for the reference design, computed here from the paper's formula."""
    prm = P.load(REFERENCE)
    rep = model.build(prm, REFERENCE.read_bytes(), tmp_path, Options(figures=False))
    c = math.cos(math.pi / 8)
    rs, rr = 1.3, 0.5
    bound = (rs + rr * c) / 2 - math.sqrt(rs**2 + rr**2 - 2 * rr * rs * c) / 2
    row = next(q for q in rep.quantities if q.key == "d_max_bound")
    assert float(row.decimal) == pytest.approx(bound, rel=1e-5)
    entry = rep.check("deadlock.d_max")
    assert entry.instance == rf"d_{{\max}} = 0.07 < {bound:.5f}"
    assert entry.chain == ("eq5", "eq6", "eq10", "eq16", "eq17")
    n0 = 2 * math.pi / math.acos(1 - (1.38 + 0.5) ** 2 / (2 * 2.14**2))
    assert float(next(q for q in rep.quantities if q.key == "n0.t1").decimal) == pytest.approx(n0, rel=1e-5)


def test_obligations_map_to_lemmas_by_paper_reference() -> None:
    assert model.paper_refs("Eqs. 15, 16, 17 with Eq. 10") == (frozenset(), frozenset({10, 15, 16, 17}))
    assert model.paper_refs("Eqs. 5-6 (corrected)") == (frozenset(), frozenset({5, 6}))
    assert model.paper_refs("Algorithm 1 with zero readings; V.3 (2) lower bound")[0] == frozenset({"V.3"})
    assert model.rests_on("Lemma V.3", "Lemma V.3 (3)-(4), Eq. 17")
    assert model.rests_on("Lemma V.5", "Eq. 18, Lemma V.5 (1)")
    assert not model.rests_on("Lemma V.5", "Eq. 17 (tightness)")
    assert not model.rests_on("Sec. II", "Eq. 17")


# --------------------------------------------------------------------------------------
# Reproducibility and reports/


def test_two_runs_give_identical_files(tmp_path: Path) -> None:
    src = small_file(tmp_path)
    outs = []
    for run in ("a", "b"):
        d = tmp_path / run
        d.mkdir()
        render_both(src, d, "r", Options(simulate=1))
        outs.append({p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()})
    assert outs[0].keys() == outs[1].keys() and {"r.md", "r.pdf", "r_files/trajectory.png"} <= outs[0].keys()
    for k in outs[0]:
        assert outs[0][k] == outs[1][k], k


def test_reports_of_two_examples_are_fresh(tmp_path: Path) -> None:
    for ex in (REFERENCE, VIOLATED):
        w = regen._one(str(ROOT), str(ex), str(tmp_path))
        committed = ROOT / "reports" / f"{w.stem}.json"
        assert committed.exists(), f"reports/{w.stem}.json missing: run python -m encapverify.reporting --regenerate"
        fresh = json.loads((tmp_path / f"{w.stem}.json").read_text())
        assert meaning.differences(json.loads(committed.read_text()), fresh) == []
        assert {f"{w.stem}.md", f"{w.stem}.pdf"} <= {p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*")}


def test_meaning_leaves_out_versions_and_typesetting(tmp_path: Path) -> None:
    import dataclasses

    rep = model.build(P.load(REFERENCE), REFERENCE.read_bytes(), tmp_path, Options(figures=False))
    other = dataclasses.replace(rep, versions=(("sympy", "0.0"), ("z3-solver", "9.9.9.9")),
                                checks=tuple(dataclasses.replace(c, condition=c.condition + r"\,") for c in rep.checks))
    assert meaning.meaning(other) == meaning.meaning(rep)
    assert "9.9.9.9" not in meaning.dumps(meaning.meaning(other))
    worse = dataclasses.replace(rep, checks=(dataclasses.replace(rep.checks[0], verdict="violated"), *rep.checks[1:]))
    assert meaning.differences(meaning.meaning(rep), meaning.meaning(worse)) == [
        'checks[0].verdict: "holds" -> "violated"']
    shown = dataclasses.replace(rep, figures=(model.Figure("eq17", "eq17.png", "Eq. 17 against p", "caption"),))
    assert meaning.differences(meaning.meaning(shown), meaning.meaning(rep)) == ["figures[eq17]: removed"]


@pytest.mark.slow
def test_every_report_and_the_derivation_cache_are_fresh() -> None:
    assert regen.stale() == []
    assert regen.derivations_stale() == []


@pytest.mark.slow
def test_check_fresh_detects_a_stale_report(tmp_path: Path) -> None:
    (tmp_path / "examples").mkdir()
    (tmp_path / "examples" / "reference.toml").write_bytes(REFERENCE.read_bytes())
    regen.generate(tmp_path, tmp_path / "reports", workers=1)
    assert regen.stale(tmp_path) == []
    js = tmp_path / "reports" / "reference.json"
    doc = json.loads(js.read_text())
    doc["checks"][2]["verdict"] = "violated"
    js.write_text(json.dumps(doc))
    (tmp_path / "reports" / "extra.json").write_text("{}")
    (tmp_path / "reports" / "reference.md").write_text("edited by hand: not compared")
    assert regen.stale(tmp_path) == ["reports/extra.json: no longer generated",
                                     "reports/reference.json: means something else now:",
                                     '    checks[2].verdict: "violated" -> "holds"']


def test_derivation_cache_compared_without_typesetting() -> None:
    from encapverify.reporting import derivcache

    old = json.loads(derivcache.CACHE_PATH.read_text())
    retyped = json.loads(json.dumps(old))
    retyped["derivations"][0]["steps"][0]["latex"] += r"\,"
    retyped["derivations"][0]["results"][0][1] = "x"
    assert derivcache.differences(old, retyped) == []
    retyped["derivations"][0]["steps"][0]["verified"] = False
    assert len(derivcache.differences(old, retyped)) == 1


# --------------------------------------------------------------------------------------
# Command line


def test_cli_writes_a_report(tmp_path: Path) -> None:
    out, err = io.StringIO(), io.StringIO()
    assert main(["report", str(VIOLATED), "-o", str(tmp_path / "x.pdf")], out, err) == 0
    assert out.getvalue() == f"wrote {tmp_path / 'x.pdf'}\n"
    assert (tmp_path / "x.pdf").read_bytes().startswith(b"%PDF")


@pytest.mark.parametrize(("argv", "needle"), [
    (["report", "REF", "-o", "OUT/x.txt"], "must end in .md or .pdf"),
    (["report", "missing.toml", "-o", "OUT/x.md"], "missing.toml"),
    (["report", "REF", "-o", "OUT/nodir/x.md"], "does not exist"),
    (["report", "REF", "-o", "OUT/x.md", "--simulate", "0"], "at least 1 episode"),
    (["report", "REF", "-o", "OUT/x.md", "--falsify", "-3"], "positive finite number of seconds"),
])
def test_cli_bad_input_exits_2(tmp_path: Path, argv: list[str], needle: str) -> None:
    argv = [a.replace("REF", str(REFERENCE)).replace("OUT", str(tmp_path)) for a in argv]
    out, err = io.StringIO(), io.StringIO()
    import contextlib

    with contextlib.redirect_stderr(err):
        code = main(argv, out, err)
    assert code == 2
    assert needle in err.getvalue()
    assert "Traceback" not in err.getvalue()


@pytest.mark.slow
def test_falsification_section(tmp_path: Path) -> None:
    out = tmp_path / "f.md"
    write(small_file(tmp_path), out, Options(falsify=4))
    section = out.read_text().split("## Falsification", 1)[1].split("\n## ", 1)[0]
    assert "| safety |" in section and "| liveness |" in section
    # as `falsify FILE --budget 4` on a file of 120 steps, the campaign leaves deadlock out, and says why
    assert "| deadlock |" not in section
    assert "Not attacked: deadlock (Lemma V.3): a deadlock is a stall of 1000 consecutive steps" in section


@pytest.mark.parametrize("name", ["reference.toml", "corrected.toml"])
def test_the_report_runs_the_campaign_falsify_runs_with_its_budget(name: str, monkeypatch: pytest.MonkeyPatch) -> None:
    """``report --falsify B`` runs ``encapverify falsify FILE --budget B``'s campaign: the file's own
    ``simulation.seed`` (docs/interface.md 5.1), and for a corrected-preset file cases inside the corrected
    premises (the campaign is captured here, not run)."""
    import encapverify.falsifier as falsifier
    from encapverify.api import falsify_config

    seen = []

    class Stop(Exception):
        pass

    def capture(params: object, config: object, **kw: object) -> None:
        seen.append(config)
        raise Stop

    monkeypatch.setattr(falsifier, "campaign", capture)
    prm = P.load(EXAMPLES / name)
    with pytest.raises(Stop):
        model.falsify_summary(prm, 3.0)
    [config] = seen
    assert config == falsify_config(prm, examples=None, budget=3.0)
    assert config.seed == prm.simulation.seed == 1 and config.budget == 3.0 and config.examples is None
    assert config.space.corrected == (name == "corrected.toml")


def test_falsification_and_counterexample_render_in_both_formats(tmp_path: Path) -> None:
    """A campaign summary with a counterexample, rendered without running a campaign."""
    import dataclasses

    rep = model.build(P.load(REFERENCE), REFERENCE.read_bytes(), tmp_path, Options(figures=False))
    toml_text = 'name = "cx.safety.0"\n\n[robot]\nradius = 0.5\nsignal = { law = "inverse_square" }\n'
    fs = model.FalsifySummary(7.0, 3, (("safety", True, 4, 2, -0.0384), ("deadlock", False, 9, None, 0.5)),
                              (("safety", "cx.safety.0", "robots 0 and 6 are 1.1 apart at step 1", toml_text),),
                              False, ("deadlock.d_max",))
    rep = dataclasses.replace(rep, falsification=fs)
    md = markdown.render(rep, "f_files")
    section = md.split("## Falsification", 1)[1].split("\n## ", 1)[0]
    assert "| safety | yes | 4 | 2 | -0.0384 |" in section
    assert "| deadlock | no | 9 | - | 0.5 |" in section
    assert "deadlock.d\\_max" in section and "```toml\n" + toml_text.rstrip("\n") + "\n```" in section
    src = tmp_path / "f.typ"
    src.write_text(typstdoc.render(rep, ""))
    text = pdf_text_bytes(typst.compile(str(src), ignore_system_fonts=True))
    flat = text.split("Falsification", 2)[-1]
    assert 'name = "cx.safety.0"' in flat and "radius = 0.5" in flat
    assert "Counterexample to safety" in flat


def test_markdown_tables_are_well_formed(reference_files: tuple[Path, Path], violated_files: tuple[Path, Path]) -> None:
    """Every table row has its header's number of cells: no cell text splits a row."""
    cell_bar = re.compile(r"(?<!\\)\|")
    for md in (reference_files[0], violated_files[0]):
        lines = md.read_text().splitlines()
        i = 0
        tables = 0
        while i < len(lines):
            if lines[i].startswith("| ") and i + 1 < len(lines) and lines[i + 1].startswith("|---"):
                width = len(cell_bar.findall(lines[i]))
                j = i + 2
                while j < len(lines) and lines[j].startswith("|"):
                    assert len(cell_bar.findall(lines[j])) == width, (md.name, lines[j])
                    j += 1
                tables += 1
                i = j
            else:
                i += 1
        assert tables >= 6
    assert markdown.im(r"\left|x\right|") == r"$`\left\vert x\right\vert `$"


def joined(points: list[tuple[str, list[str]]]) -> str:
    return " ".join(" ".join(([op] if op else []) + terms) for op, terms in points)


def test_long_formulas_break_only_at_top_level_operators() -> None:
    typ = texmath.to_typst(r"\left(x_{1} + x_{2} \geq 0\right) \Rightarrow - y + \frac{a + b}{2} \leq 1 \Leftrightarrow z > 2")
    points = texmath.break_points(typ)
    assert points == [("", ["( x_1 + x_2 ≥ 0 )"]), ("⇒", ["- y", "+ frac(a + b, 2)"]), ("≤", ["1"]),
                      ("⇔", ["z"]), (">", ["2"])]
    assert joined(points) == typ
    # nothing inside brackets, fractions, roots or strings is cut; a leading minus is unary
    inner = texmath.to_typst(r"\sqrt{a + b = c} - \text{x + y}")
    assert texmath.break_points(inner) == [("", ['sqrt(a + b = c)', '- "x + y"'])]
    assert texmath.break_points("- a") == [("", ["- a"])]
    # a LaTeX slash stays a slash (a bare "/" would be a fraction in Typst)
    assert texmath.to_typst(r"\cos(2\pi/n_g)") == "cos ( 2 pi \\/ n_g )"


def probe_display(latex: str, width_cm: float) -> dict[str, float]:
    """The width (as a fraction of the line) and height of a display formula set in a page
    ``width_cm`` wide, measured by Typst."""
    import tempfile

    src = ("#set document(date: none)\n" f"#set page(width: {width_cm}cm, height: auto, margin: 1cm)\n" + typstdoc.FIT
           + "#layout(size => {\n  let b = " + typstdoc.math(latex, block=True)[1:] + "\n"
           "  let m = measure(b, width: size.width)\n"
           "  [#b #metadata((width: m.width / size.width, height: m.height.pt())) <probe>]\n})\n")
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "probe.typ"
        f.write_text(src)
        return json.loads(typst.query(str(f), "<probe>", field="value", one=True, ignore_system_fonts=True))


def test_long_formula_breaks_at_a_top_level_sum_and_never_overflows() -> None:
    """The Eq. 10 boundary threshold I_e^safe of the reference design, a sum of two tall fractions:
    on one line in a wide page; in a narrow one cut before its top-level + into two lines that fit."""
    prm = P.load(REFERENCE)
    rows, _ = model.quantity_rows(prm, check_params(prm).derived, 10.0)
    closed = next(r.closed for r in rows if r.key == "I_safe.boundary")
    wide, narrow = probe_display(closed, 40), probe_display(closed, 9)
    assert wide["width"] < 0.5
    assert 0.8 < narrow["width"] <= 1.0
    assert narrow["height"] > 1.6 * wide["height"]  # two lines, each as tall as the formula



def test_both_theories_in_both_formats(reference_files: tuple[Path, Path]) -> None:
    md, pdf = reference_files
    text = " ".join(md.read_text().split())
    assert ("| the paper's premises (the verdict of this report) | **holds** | 17 checks: 17 hold, 0 violated, 0 unknown |\n"
            "| the corrected theory (docs/theory.md) | **violated** | 26 further checks: 22 hold, 2 violated, 2 unknown |") \
        in md.read_text()
    for cid in ("corrected.certificate.free_step", "corrected.boundary.reading", "corrected.deadlock.sensors",
                "corrected.target.free_step.t1", "corrected.boundary.below_threshold", "corrected.target.below_threshold.t1",
                "corrected.target.threshold_scale", "corrected.sensors.float_gap", "corrected.deadlock.corridor",
                "corrected.liveness.ring.t1", "corrected.open.deadlock"):
        assert f"`{cid}`" in text
    flat = " ".join(pdf_text(pdf).split())
    assert "The paper's premises holds" in flat and "The corrected theory violated" in flat
    assert "corrected.open.deadlock" in flat


# --------------------------------------------------------------------------------------
# What the report prints: sentences, typeset formulas once, defaults, figure labels

TWO_TARGETS = EXAMPLES / "broken" / "assumption1-targets-too-close.toml"


def test_decided_by_is_a_sentence_for_every_method() -> None:
    assert model.decided_by("exact (rational arithmetic)") == "Decided by exact rational arithmetic."
    assert model.decided_by("interval arithmetic (160 bits)") == (
        "Decided by interval arithmetic over rationals at 160 bits, rounding outward.")
    assert model.decided_by("z3 (nlsat, both polarities)").startswith("Decided by z3 (nonlinear real arithmetic)")
    assert model.decided_by("z3 answered unknown/sat within 10 s") == (
        "Undecided: z3 answered unknown for the condition and sat for its negation within 10 s.")
    assert model.decided_by("constructive (square lattice witness)") == (
        "Decided by construction: a square lattice placement, checked exactly, is a witness.")
    assert model.decided_by("exact", "assumption3.monotone.robot").startswith("Decided exactly, by a proof for each signal law")
    assert model.decided_by("exact", "audit.liveness.capacity.t1") == "Decided exactly."
    assert model.decided_by("a new method") == "Decided by a new method."
    src = typstdoc.render(model.build(P.load(REFERENCE), REFERENCE.read_bytes(), Path("unused"), Options(figures=False)), "")
    assert "by exact (" not in src and "decided by interval arithmetic (" not in src.lower()
    # geometry, target separation, robot count, initial clearance and sensor count
    assert src.count("Decided by exact rational arithmetic.") == 5
    assert "Decided exactly: the two sides are equal, a tie" in src  # liveness.annulus.t1, a tie that holds


def _prose(typst_source: str) -> str:
    """The prose of Typst source: display formulas, inline math and monospace text removed."""
    out, i = [], 0
    while i < len(typst_source):
        if typst_source.startswith("#mathlines(", i):
            depth, in_str, j = 0, False, i + len("#mathlines")
            while True:
                ch = typst_source[j]
                if in_str:
                    if ch == "\\":
                        j += 1
                    elif ch == '"':
                        in_str = False
                elif ch == '"':
                    in_str = True
                elif ch == "(":
                    depth += 1
                elif ch == ")":
                    depth -= 1
                    if depth == 0:
                        break
                j += 1
            i = j + 1
            continue
        out.append(typst_source[i])
        i += 1
    text = "".join(out)
    text = re.sub(r"(?<!\\)\$[^$]*(?<!\\)\$", " ", text)
    return re.sub(r'#raw\("(?:[^"\\]|\\.)*"\)', " ", text)


@pytest.mark.parametrize("source", [REFERENCE, VIOLATED, EXAMPLES / "broken" / "safety-influence-target.toml"])
def test_no_formula_printed_in_plain_notation_beside_its_typeset_form(source: Path) -> None:
    """A check whose comparison is typeset with this file's numbers does not print it again in plain
    notation, in either format; the quantities' notes and names are typeset too."""
    rep = model.build(P.load(source), source.read_bytes(), Path("unused"), Options(figures=False))
    src = typstdoc.render(rep, "")
    md = markdown.render(rep, "f")
    shown = [c for c in (*rep.checks, *(a.check for a in rep.audit)) if c.instance]
    assert len(shown) >= 10
    for c in shown:
        assert typstdoc.esc(c.message) not in src and markdown.esc(c.message) not in md, c.id
        assert typstdoc.math(c.instance) in src and markdown.im(c.instance) in md
    ascii_forms = ("sqrt(", "^safe", "^encap", "d_max", "beta_", "B_r^-1", "I_r^safe", "pi/p", "cos(pi", ">=", "<=")
    quantities = src.split("\n= Derived quantities")[1].split("\n= Checks")[0]
    sections = {c.id: src.split(f" <{typstdoc.check_label(c.id)}>\n", 1)[1].split("\n== ", 1)[0].split("\n= ", 1)[0]
                for c in shown}
    for where, text in [("quantities", quantities), *sections.items()]:
        # a repair names the file's keys; an audit check quotes the paper's refuted claim, in words of its obligation
        prose = _prose("\n".join(ln for ln in text.splitlines()
                                 if "#block(fill" not in ln and not ln.startswith("The paper's claim, refuted:")))
        for ascii_form in ascii_forms:
            assert typstdoc.esc(ascii_form) not in prose, (where, ascii_form)
    # a derivation step that is only its own words is printed once
    steps = [st for d in rep.derivations for st in d.steps if texmath.text_of(st.latex) == st.text]
    assert steps
    for st in steps:
        assert src.count(typstdoc.esc(st.text)) == 1 and md.count(markdown.esc(st.text)) == 1, st.text


def test_parameter_table_marks_the_defaults_the_file_does_not_set(tmp_path: Path) -> None:
    text = REFERENCE.read_text()
    assert "level = 0.0\n" in text and "seed = 1\n" in text and 'signal = { law = "inverse_square" }\n' in text
    omitted = text.replace("level = 0.0\n", "").replace("seed = 1\n", "")
    omitted = omitted.replace('[target_defaults]', '[target_defaults]\n', 1)
    omitted = re.sub(r'(\[target_defaults\][^\[]*?)signal = \{ law = "inverse_square" \}\n', r"\1", omitted, count=1)
    f = tmp_path / "omits.toml"
    f.write_text(omitted)
    prm = P.load(f)
    assert {"noise.level", "simulation.seed", "target_defaults.signal"}.isdisjoint(prm.given or ())
    assert {"noise.mode", "target_defaults.radius", "targets[0].center"} <= (prm.given or frozenset())
    rows = model.parameter_rows(prm)
    assert {r.key for r in rows if r.default} == {"noise.level", "simulation.seed", "targets.t1.signal", "swarm.initial"}
    assert {r.key for r in model.parameter_rows(P.load(REFERENCE)) if r.default} == {"swarm.initial"}
    rep = model.build(prm, f.read_bytes(), tmp_path, Options(figures=False))
    assert rep.defaults_known
    md = markdown.render(rep, "f")
    assert "| noise | `noise.level` | $`\\sigma`$ | 0 *(default)* | 1 |" in md
    assert "| simulation | `simulation.seed` |  | 1 *(default)* |" in md
    assert "| robot | `robot.d_max` | $`d_{\\max}`$ | 0.07 | length per step |" in md
    src = typstdoc.render(rep, "")
    assert src.count("[_default_]") == 4 and "Values marked _default_ are not set in the file" in src
    assert meaning.meaning(rep)["parameter_defaults"] == ["swarm.initial", "targets.t1.signal", "noise.level",
                                                          "simulation.seed"]
    # parameters built in code do not know which keys a file set: nothing is marked
    import dataclasses

    unknown = model.build(dataclasses.replace(prm, given=None), f.read_bytes(), tmp_path, Options(figures=False))
    assert not unknown.defaults_known and not any(r.default for r in unknown.params)
    assert "(default)" not in markdown.render(unknown, "f")


def _figure_texts(fig: object) -> list[str]:
    texts = []
    for ax in fig.axes:  # type: ignore[attr-defined]
        texts += [ax.get_xlabel(), ax.get_ylabel(), ax.get_title()]
        legend = ax.get_legend()
        texts += [t.get_text() for t in legend.get_texts()] if legend is not None else []
    return texts


def test_design_plot_labels_are_mathtext() -> None:
    import matplotlib.pyplot as plt

    from encapverify import plots

    figs = dict(plots.design_figures(P.load(REFERENCE)))
    try:
        ax17, ax18, region = (figs[n].axes[0] for n in plots.FILES)
        assert (ax17.get_xlabel(), ax17.get_ylabel()) == ("number of sensors $p$", r"$d_{\max}$ bound / $r_r$")
        assert (ax18.get_xlabel(), ax18.get_ylabel()) == (r"$r_g^{\mathrm{encap}}$", "$n_0$")
        assert (region.get_xlabel(), region.get_ylabel()) == (r"$d_{\max}$", r"$\beta_r$")
        assert ax17.get_title() == r"Step bound against $p$ ($r_r^{\mathrm{safe}}$ = 2.6 $r_r$)"
        legend18 = [t.get_text() for t in ax18.get_legend().get_texts()]
        assert r"$n_0 = 2\pi / \arccos(1 - (\beta_r + r_r)^2 / (2 R^2))$" in legend18
        assert r"t1: $r_g^{\mathrm{encap}}$ = 2.14, $n_g$ = 6" in legend18
        for name, fig in figs.items():
            texts = _figure_texts(fig)
            assert sum("$" in t for t in texts) >= 5, name
            for t in texts:
                outside = re.sub(r"\$[^$]*\$", "", t)  # no symbol spelled in plain notation outside mathtext
                assert not re.search(r"[A-Za-z]_[A-Za-z0-9]|\^|beta|pi/", outside), (name, t)
            fig.canvas.draw()  # mathtext parses every label
    finally:
        for fig in figs.values():
            plt.close(fig)


def test_each_target_has_its_own_colour_in_the_design_plots() -> None:
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_hex

    from encapverify import plots

    prm = P.load(TWO_TARGETS)
    assert [t.name for t in prm.targets] == ["t1", "t2"]
    figs = dict(plots.design_figures(prm))
    try:
        def colours(ax: object, prefix: str) -> list[str]:
            return [to_hex(ln.get_color()) for ln in ax.get_lines() if ln.get_label().startswith(prefix)]  # type: ignore[attr-defined]

        ax18 = figs["n0_vs_r_encap.png"].axes[0]
        t1, t2 = colours(ax18, "t1:"), colours(ax18, "t2:")
        assert len(t1) == len(t2) == 1 and t1 != t2
        curve = colours(ax18, "$n_0 =")
        assert curve and curve[0] not in t1 + t2
        region = figs["feasible_dmax_beta.png"].axes[0]
        for prefix in ("V.5 (2) for", "V.5 (1) for"):
            a, b = colours(region, f"{prefix} t1"), colours(region, f"{prefix} t2")
            assert len(a) == len(b) == 1 and a != b, prefix
            assert a == t1 and b == t2  # a target keeps its colour from plot to plot
    finally:
        for fig in figs.values():
            plt.close(fig)
    styles = plots.target_styles(20)
    assert len({to_hex(c) for c, _, _ in styles}) == 20
    assert [m for _, m, _ in styles[:3]] == ["*", "D", "s"] and styles[0][2] > styles[1][2]


def test_the_summary_shows_the_simulation_evidence(tmp_path) -> None:
    """With --simulate, the summary page gives the success rate with its interval, and says when
    the premises hold but the rate is far below their promise."""
    import dataclasses
    import io as _io

    from encapverify.cli import main as cli_main
    from tests.conftest import EXAMPLES as EX

    short = tmp_path / "short.toml"
    short.write_text((EX / "reference.toml").read_text().replace("steps = 3000", "steps = 60"))
    out = tmp_path / "r.md"
    assert cli_main(["report", str(short), "-o", str(out), "--simulate", "2"], _io.StringIO(), _io.StringIO()) == 0
    text = out.read_text(encoding="utf-8")
    summary = text.split("End of summary", 1)[0]
    assert "**Evidence:** simulation of 2 episodes x 60 steps: " in summary and "95 % interval" in summary

    from encapverify.reporting import load_source
    from encapverify.reporting.model import Options, build

    prm, src = load_source(short)
    rep = build(prm, src, tmp_path / "f", Options(simulate=2))
    assert rep.simulation is not None and rep.verdict == "holds"
    failing = dataclasses.replace(rep, simulation=dataclasses.replace(rep.simulation, success_rate=0.0, episodes=10))
    lines = failing.evidence_lines()
    assert len(lines) == 2 and lines[1].startswith("Far below the promise") and "0 of 10 episodes" in lines[1]
