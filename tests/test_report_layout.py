"""Reports that print and display with nothing cut, for every bundled case.

PDF: WeasyPrint's layout tree of each report, page by page -- every box (figures, tables, their
rows and cells, paragraphs) must lie inside the page's content area, and every figure must be
in the document. HTML: headless Chromium at 1280 px -- no horizontal scrolling, every figure
laid out with a size, no figure or table wider than the text column; a full-page screenshot of
each case is kept under output/screenshots/ (output/ is git-ignored) for people to look at.
"""

from __future__ import annotations

import html as html_lib
import json
import os
import re
import shutil
import subprocess

import pytest

from tests.conftest import CASES, ROOT

STEMS = sorted(p.stem for p in CASES.glob("*.yaml"))
TOLERANCE = 0.5  # CSS px (1/96 in): rounding in the layout, not an overflow


def boxes_outside(document, tolerance: float = TOLERANCE) -> list[str]:
    """Every box of the laid-out document that reaches past its page's content area."""
    from weasyprint.formatting_structure import boxes

    found = []
    for number, page in enumerate(document.pages, start=1):
        page_box = page._page_box
        left, top = page_box.content_box_x(), page_box.content_box_y()
        right, bottom = left + page_box.width, top + page_box.height
        for child in page_box.children:
            if isinstance(child, boxes.MarginBox):  # the footer lives in the page margin by design
                continue
            for box in child.descendants():
                if box.element_tag in ("html", "body"):  # containers: a fragment may end in the last child's bottom margin
                    continue
                x, y = box.border_box_x(), box.border_box_y()
                x_end, y_end = x + box.border_width(), y + box.border_height()
                if x < left - tolerance or y < top - tolerance or x_end > right + tolerance or y_end > bottom + tolerance:
                    found.append(f"page {number}: <{box.element_tag}> {type(box).__name__} at x {x:.0f}..{x_end:.0f}, "
                                 f"y {y:.0f}..{y_end:.0f} (content area x {left:.0f}..{right:.0f}, y {top:.0f}..{bottom:.0f})")
    return found


def figure_images(document) -> int:
    return sum(1 for page in document.pages for child in page._page_box.children for box in child.descendants()
               if box.element_tag == "img" and "figure" in (box.element.get("class") or ""))


def test_the_check_sees_a_table_too_wide_and_a_figure_too_tall():
    """The check itself: a 12-column table of long numbers and a figure taller than a page (what
    the reports had before) are found; the same content made to fit is not."""
    from mechsim.report.render import layout_pdf

    cells = "".join(f"<td class='num'>{12345.678901 * k:.6f}</td>" for k in range(12))
    wide = f"<table><tr>{cells}</tr></table>"
    tall = '<figure><svg xmlns="http://www.w3.org/2000/svg" width="480pt" height="900pt"><rect width="10" height="10"/></svg></figure>'
    page = ("<html><head><style>@page {{ size: A4; margin: 18mm 15mm }} td.num {{ white-space: nowrap }} figure {{ margin: 0 }}"
            "</style></head><body>{}</body></html>")
    assert any("<table>" in line or "<td>" in line for line in boxes_outside(layout_pdf(page.format(wide))))
    assert any("<img>" in line for line in boxes_outside(layout_pdf(page.format(tall))))
    fits = "<table><tr><td>1</td><td>2</td></tr></table>" + tall.replace("900pt", "300pt")
    assert boxes_outside(layout_pdf(page.format(fits))) == []


@pytest.mark.slow
@pytest.mark.parametrize("stem", STEMS)
def test_pdf_report_has_every_figure_and_nothing_past_the_content_area(stem, bundled_report):
    from mechsim.report.render import layout_pdf

    figures, html = bundled_report(stem)
    document = layout_pdf(html)
    outside = boxes_outside(document)
    assert not outside, f"{stem}: {len(outside)} box(es) past the content area:\n" + "\n".join(outside[:15])
    assert figure_images(document) == sum(len(v) for v in figures.values()) > 0
    assert len(document.pages) >= 2


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--hide-scrollbars"]
PROBE = """<script>window.addEventListener('load', () => {
  const style = getComputedStyle(document.body), body = document.body.getBoundingClientRect();
  const left = body.left + parseFloat(style.paddingLeft), right = body.right - parseFloat(style.paddingRight);
  const outside = [...document.querySelectorAll('figure, figure svg, table, p, h1, h2, h3, nav')]
    .filter(e => { const r = e.getBoundingClientRect(); return r.right > right + 0.5 || r.left < left - 0.5; })
    .map(e => e.tagName.toLowerCase() + (e.closest('section') ? ' in #' + e.closest('section').id : ''));
  const svgs = [...document.querySelectorAll('figure svg')].map(s => s.getBoundingClientRect());
  document.title = JSON.stringify({scroll_width: document.documentElement.scrollWidth, viewport: window.innerWidth,
    height: document.documentElement.scrollHeight, figures: svgs.length,
    sized: svgs.filter(b => b.width > 200 && b.height > 100).length, outside: outside.slice(0, 10)});
});</script></body>"""


@pytest.mark.slow
@pytest.mark.skipif(not CHROMIUM and not os.environ.get("MECHSIM_REQUIRE_CHROMIUM"),
                    reason="Debian's chromium is not installed (CI installs it and sets MECHSIM_REQUIRE_CHROMIUM=1)")
@pytest.mark.parametrize("stem", STEMS)
def test_html_report_fits_1280_px_in_headless_chromium(stem, bundled_report, tmp_path):
    assert CHROMIUM, "MECHSIM_REQUIRE_CHROMIUM is set but chromium is not installed"
    figures, html = bundled_report(stem)
    report = tmp_path / "report.html"
    report.write_text(html, encoding="utf-8")
    probed = tmp_path / "probe.html"
    probed.write_text(html.replace("</body>", PROBE), encoding="utf-8")
    flags = [*FLAGS, f"--user-data-dir={tmp_path / 'profile'}"]
    dom = subprocess.run([CHROMIUM, *flags, "--window-size=1280,900", "--dump-dom", probed.as_uri()],
                         capture_output=True, text=True, timeout=120)
    title = re.search(r"<title>(\{.*?\})</title>", dom.stdout)
    assert title, dom.stderr[-2000:]
    layout = json.loads(html_lib.unescape(title.group(1)))
    count = sum(len(v) for v in figures.values())
    assert layout["viewport"] == 1280 and layout["scroll_width"] <= 1280, layout
    assert layout["figures"] == layout["sized"] == count, layout
    assert layout["outside"] == [], layout
    screenshots = ROOT / "output" / "screenshots"
    screenshots.mkdir(parents=True, exist_ok=True)
    shot = screenshots / f"{stem}.png"
    shot.unlink(missing_ok=True)
    height = min(int(layout["height"]) + 20, 30000)
    subprocess.run([CHROMIUM, *flags, f"--window-size=1280,{height}", f"--screenshot={shot}", report.as_uri()],
                   capture_output=True, timeout=120)
    assert shot.is_file() and shot.stat().st_size > 50_000  # a blank page is a few kB
