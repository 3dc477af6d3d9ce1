"""Page helpers shared by the browser tests (the editor's fields, running a job, reading a plotly figure)."""

from __future__ import annotations

import io


def field(page, path: str):
    return page.locator(f'.field[data-path="{path}"]')


def pick_preset(page, name: str) -> None:
    page.select_option("#preset-select", name)
    page.wait_for_function("name => document.querySelector('#preset-meta').textContent.length > 0", arg=name)


def click_run(page) -> None:
    """Presses Run with the progress bar's status cleared, so waiting sees this job and not the last."""
    page.evaluate("document.querySelector('#progress').dataset.status = ''")
    page.click("#run-button")


def wait_finished(page, timeout_ms: int = 120_000) -> str:
    page.wait_for_function(
        "() => ['succeeded', 'failed', 'cancelled'].includes(document.querySelector('#progress').dataset.status)",
        timeout=timeout_ms,
    )
    return page.get_attribute("#progress", "data-status")


def run_to_result(page, server: str) -> tuple[str, dict]:
    """Press Run, wait for success and the drawn result; (job id, the result JSON from the API)."""
    import httpx

    click_run(page)
    assert wait_finished(page) == "succeeded", page.inner_text("#run-message")
    page.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
    job_id = page.get_attribute("#result-id", "title")
    return job_id, httpx.get(f"{server}/api/jobs/{job_id}/result", timeout=60).json()


def plot_info(page, plot_id: str) -> dict:
    """Traces (name, type, length) and axis titles of the plotly figure in element ``plot_id``."""
    return page.evaluate(
        """id => { const p = document.getElementById(id); const L = p._fullLayout;
           const axes = Object.keys(L).filter(k => /^[xy]axis\\d*$/.test(k)).sort();
           return { traces: p.data.map(t => ({ name: t.name, type: t.type, n: (t.x || []).length, fill: t.fill || null })),
                    titles: Object.fromEntries(axes.map(k => [k, L[k].title && L[k].title.text])) }; }""",
        plot_id,
    )


def trace_data(page, plot_id: str, name: str) -> dict:
    """{x, y} of the trace called ``name`` in figure ``plot_id``."""
    return page.evaluate(
        "([id, name]) => { const t = document.getElementById(id).data.find(t => t.name === name); return t ? { x: t.x, y: t.y } : null; }",
        [plot_id, name],
    )


def canvas_is_drawn(png: bytes) -> tuple[int, float]:
    """(number of colours, fraction of pixels away from the background colour) of a screenshot."""
    from PIL import Image

    img = Image.open(io.BytesIO(png)).convert("RGB")
    colors = img.getcolors(maxcolors=1 << 20) or []
    background = max(colors)[1]
    covered = sum(n for n, c in colors if max(abs(a - b) for a, b in zip(c, background)) > 24) / (img.width * img.height)
    return len(colors), covered


CLIPPED_TEXT_JS = """id => {
  // every text of the figure (tick labels, axis titles, legend, annotations) inside the figure's box
  const p = document.getElementById(id); const box = p.getBoundingClientRect(); const out = [];
  for (const t of p.querySelectorAll('svg text')) {
    const r = t.getBoundingClientRect();
    if (!t.textContent.trim() || r.width === 0) continue;
    if (r.left < box.left - 1 || r.right > box.right + 1 || r.top < box.top - 1 || r.bottom > box.bottom + 1) out.push(t.textContent);
  }
  return out;
}"""


def clipped_texts(page, plot_id: str) -> list[str]:
    """Texts of a figure drawn (partly) outside its own box, i.e. cut off."""
    return page.evaluate(CLIPPED_TEXT_JS, plot_id)


OVERLAPPING_AXIS_TEXT_JS = """() => {
  // every visible figure: axis texts (tick labels, titles) overlapping another axis' texts, or lying
  // on another subplot's plot area, measured from the DOM's bounding boxes
  const out = [];
  const hit = (a, b) => Math.min(a.right, b.right) - Math.max(a.left, b.left) > 1 && Math.min(a.bottom, b.bottom) - Math.max(a.top, b.top) > 1;
  for (const p of document.querySelectorAll('.js-plotly-plot')) {
    if (!p.offsetParent || !p._fullLayout || !p._fullLayout._plots) continue;
    const box = p.getBoundingClientRect();
    const areas = Object.entries(p._fullLayout._plots).filter(([, sp]) => sp.xaxis && sp.yaxis && !sp.xaxis.overlaying).map(([name, sp]) => [name, {
      left: box.left + sp.xaxis._offset, right: box.left + sp.xaxis._offset + sp.xaxis._length,
      top: box.top + sp.yaxis._offset, bottom: box.top + sp.yaxis._offset + sp.yaxis._length }]);
    const items = [];
    for (const [name] of areas) {
      const sp = p.querySelector('g.subplot.' + name);
      if (sp) for (const t of sp.querySelectorAll('.xaxislayer-above text, .yaxislayer-above text')) items.push([name, t]);
    }
    for (const t of p.querySelectorAll('.infolayer text[class$="title"]')) {
      const ax = t.getAttribute('class').replace('title', '');
      const owner = areas.find(([name]) => (name.match(/^(x\\d*)(y\\d*)$/) || []).slice(1).includes(ax));
      if (owner) items.push([owner[0], t]);
    }
    const boxes = items.map(([g, t]) => [g, t.textContent, t.getBoundingClientRect()]).filter(([, s, r]) => s.trim() && r.width > 0);
    for (let i = 0; i < boxes.length; i++) {
      for (let j = i + 1; j < boxes.length; j++) if (boxes[i][0] !== boxes[j][0] && hit(boxes[i][2], boxes[j][2])) out.push(p.id + ': "' + boxes[i][1] + '" overlaps "' + boxes[j][1] + '"');
      for (const [name, area] of areas) if (name !== boxes[i][0] && hit(boxes[i][2], area)) out.push(p.id + ': "' + boxes[i][1] + '" lies on the plot area of ' + name);
    }
  }
  return out;
}"""


def overlapping_axis_texts(page) -> list[str]:
    """Axis labels of the shown figures that overlap another axis' labels or plot area."""
    return page.evaluate(OVERLAPPING_AXIS_TEXT_JS)
