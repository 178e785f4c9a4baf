"""The HTML report: one self-contained page per gain set, every text escaped, figures drawn from the runs the
check made."""

import base64
import io
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

from lyapcert.core.gainfile import load_gain_file
from lyapcert.engine import confirmation
from lyapcert.engine.runner import verify
from lyapcert.html_report import index_html, report_html, report_figures
from lyapcert.registry import gains_dir, get_proof

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.sources, self.links, self.ids, self.text = [], [], [], set(), []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        self.tags.append(tag)
        if "src" in attrs:
            self.sources.append(attrs["src"])
        if "href" in attrs:
            self.links.append(attrs["href"])
        if "id" in attrs:
            self.ids.add(attrs["id"])

    def handle_data(self, data):
        self.text.append(data)


def _parse(text):
    page = _Page()
    page.feed(text)
    return page


def _body(message):
    obligation = {"id": "A1", "label": "a <b>label</b>", "statement": "s", "math": "x < 0", "kind": "hypothesis",
                  "method": "EXACT", "required": "proved", "expected": "proved", "verdict": "refuted",
                  "message": message, "margin": "-1/3", "witness": {"x": [0.5, "1/3"]}, "certificates": [],
                  "details": {"note": "</pre><script>x</script>"}, "seconds": 0.25, "caused_by": []}
    return {"proof": "demo", "title": "t", "paper": "p", "verdict": "refuted", "summary": {"hypotheses_not_met": ["A1"]},
            "gain_set": {"name": "g", "path": "g.toml", "sha256": "ab" * 32}, "obligations": [obligation],
            "versions": {"lyapcert": "0"}, "seconds": 1.0}


def test_every_text_is_escaped_and_nothing_is_loaded_from_outside():
    page_text = report_html(_body("<script>alert(1)</script> & more"), [("fig", PNG_MAGIC + b"rest")])
    page = _parse(page_text)
    assert "script" not in page.tags and "link" not in page.tags and "iframe" not in page.tags
    assert all(src.startswith("data:image/png;base64,") for src in page.sources) and len(page.sources) == 1
    assert all(href.startswith("#") for href in page.links)
    assert "A1" in page.ids
    text = "".join(page.text)
    assert "<script>alert(1)</script> & more" in text  # shown as text, not run
    assert "a <b>label</b>" in text
    # the not-as-expected row is marked
    assert re.search(r'<tr class="mismatch">', page_text)


def test_the_index_links_every_page():
    page = _parse(index_html([("a.b.html", "a", "b", "proved", 3, 0), ("a.c.html", "a", "c", "refuted", 3, 1)]))
    assert page.links == ["a.b.html", "a.c.html"]
    assert "1 with obligations not as expected" in "".join(page.text)


def test_figures_are_drawn_from_the_runs_the_check_made(monkeypatch):
    proof = get_proof("rigid-position-feedback")
    gains = load_gain_file(gains_dir() / "rigid-position-feedback.refuted.toml", proof.schema, proof.id)
    report = verify(proof, gains)
    calls = []
    original = confirmation.run_plan
    monkeypatch.setattr(confirmation, "run_plan", lambda *a, **k: calls.append(a) or original(*a, **k))
    figures, note = report_figures(proof, gains, report.results)
    assert calls == []  # no extra run
    assert len(figures) == 1 and figures[0][1].startswith(PNG_MAGIC)
    assert "spurious equilibrium" in note
    page = _parse(report_html(report.to_dict(), figures, note))
    assert {o.id for o in proof.obligations} <= page.ids
    image = base64.b64decode(page.sources[0].partition(",")[2])
    assert image == figures[0][1]


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "lyapcert", *args], capture_output=True, text=True, cwd=cwd)


@pytest.mark.slow  # ecf-transform's figures integrate its loops again (36 s)
def test_check_html_writes_an_index_and_a_page_per_set(tmp_path):
    run = _cli("check", "--proof", "ecf-transform", "--workers", "1", "--html", str(tmp_path / "html"), cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    index = _parse((tmp_path / "html" / "index.html").read_text())
    assert sorted(index.links) == ["ecf-transform.bounded-reference.html", "ecf-transform.paper.html"]
    for link in index.links:
        page = _parse((tmp_path / "html" / link).read_text())
        assert "O1" in page.ids
        assert all(src.startswith("data:image/png;base64,") for src in page.sources)


@pytest.mark.parametrize("command", [["verify", "ecf-transform", "--gains", "GAINS", "--html", "OUT"],
                                     ["check", "--proof", "ecf-transform", "--html", "OUT"]])
def test_a_bad_html_target_is_refused_in_one_line_before_any_work(tmp_path, command):
    target = tmp_path / "taken"
    target.mkdir() if command[0] == "verify" else target.write_text("keep")
    args = [str(gains_dir() / "ecf-transform.paper.toml") if a == "GAINS" else str(target) if a == "OUT" else a
            for a in command]
    run = _cli(*args, cwd=tmp_path)
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1 and "--html" in run.stderr
    assert target.exists() and (target.is_dir() or target.read_text() == "keep")


CHROMIUM = next((path for path in ("/usr/bin/chromium", "/usr/bin/chromium-browser") if Path(path).exists()), None)


@pytest.mark.skipif(CHROMIUM is None, reason="no system Chromium (Debian: apt-get install chromium); the pip-only "
                                            "test command cannot install one")
def test_the_report_renders_in_a_real_headless_browser(tmp_path):
    """The rigid arm's refuted set, as a reviewer opens it: Chromium renders the page offline with no console
    message, the rendered document holds every obligation, every figure is an inline PNG that decodes, and the
    screenshot is not blank."""
    from matplotlib.image import imread

    page = tmp_path / "report.html"
    run = _cli("verify", "rigid-position-feedback", "--gains", str(gains_dir() / "rigid-position-feedback.refuted.toml"),
               "--html", str(page), "--quiet", cwd=tmp_path)
    assert run.returncode == 1, run.stderr  # refuted, as the set records
    shot = tmp_path / "report.png"
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             f"--user-data-dir={tmp_path / 'profile'}", "--enable-logging=stderr", "--v=0", "--window-size=1280,2400"]
    dom = subprocess.run([CHROMIUM, *flags, "--dump-dom", page.as_uri()], capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert "CONSOLE" not in dom.stderr and "Uncaught" not in dom.stderr, dom.stderr[-2000:]
    rendered = _parse(dom.stdout)
    assert {o.id for o in get_proof("rigid-position-feedback").obligations} <= rendered.ids
    assert "refuted" in "".join(rendered.text)
    assert rendered.sources, "the page shows no figure"
    for source in rendered.sources:  # each figure is a PNG that decodes, inline
        assert source.startswith("data:image/png;base64,")
        assert imread(io.BytesIO(base64.b64decode(source.partition(",")[2])), format="png").size > 0
    screenshot = subprocess.run([CHROMIUM, *flags, f"--screenshot={shot}", page.as_uri()], capture_output=True,
                                text=True, timeout=120)
    assert screenshot.returncode == 0 and shot.exists(), screenshot.stderr[-2000:]
    pixels = imread(shot)[..., :3]
    assert pixels.shape[:2] == (2400, 1280)
    assert (pixels.min(axis=2) < 0.9).mean() > 0.02  # text, table rules and the figure: not a blank page



def test_a_margin_with_its_exact_value_shows_as_a_number():
    from fractions import Fraction

    from lyapcert.report import format_margin

    assert format_margin({"float": -18.050112276589246, "exact": "-10161309865355367/562949953421312"}) == "-18.05"
    assert format_margin(Fraction(1, 3)) == "+0.3333" and format_margin("1/3") == "1/3" and format_margin(None) == "—"
