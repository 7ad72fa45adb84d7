"""The demo's summaries and drawing, on synthetic outcomes and frames (no simulation): the per-specification
attribution of physical failures (``physical_consequence``, "none measured"), the failure totals, the choice of
the environments the GIF shows, and the GIF's label layout (inside its panel, no overlaps, for 8 fingers)."""
from __future__ import annotations

import itertools
from types import SimpleNamespace

import numpy as np
import pytest
from PIL import Image, ImageDraw

from jaxsim.manipulation import demo
from jaxsim.manipulation.model import Params


def _outcome(spec_violations, failed_after, failures=None):
    arr = lambda d: {k: np.asarray(v, np.int64) for k, v in d.items()}  # noqa: E731
    return SimpleNamespace(spec_violations=arr(spec_violations), failed_after=arr(failed_after),
                           failures=arr(failures or {}))


# --- per specification: violations and the failures that followed them ------------------------------------------

ORDER = ("AGENT_1", "LIFT_HOLD", "ROTATE_FC", "ADJUST")          # a plant name first: skipped


def _pair():
    zeros = [0, 0, 0, 0]
    sup = _outcome({"LIFT_HOLD": zeros, "ROTATE_FC": zeros, "ADJUST": zeros},
                   {"LIFT_HOLD": zeros, "ROTATE_FC": zeros, "ADJUST": zeros})
    uns = _outcome({"LIFT_HOLD": [3, 0, 1, 2], "ROTATE_FC": [0, 5, 0, 0], "ADJUST": zeros},
                   {"LIFT_HOLD": [2, 0, 0, 1], "ROTATE_FC": [0, 0, 0, 0], "ADJUST": zeros})
    return sup, uns


def test_per_spec_counts_the_failures_within_k_per_specification():
    rows = demo.per_spec(*_pair(), ORDER)
    assert list(rows) == ["LIFT_HOLD", "ROTATE_FC", "ADJUST"]
    lift = rows["LIFT_HOLD"]
    assert lift["unsupervised_violations"] == 6 and lift["unsupervised_envs_violating"] == 3
    assert lift["unsupervised_failures_within_k"] == 3 and lift["unsupervised_envs_failed_within_k"] == 2
    assert lift["supervised_failures_within_k"] == 0 and lift["supervised_violations"] == 0
    assert all(isinstance(v, int) for k, v in lift.items() if k != "physical_consequence")


def test_physical_consequence_true_false_or_unmeasured():
    rows = demo.per_spec(*_pair(), ORDER)
    assert rows["LIFT_HOLD"]["physical_consequence"] is True         # violated, failures followed
    assert rows["ROTATE_FC"]["physical_consequence"] is False        # violated, nothing followed within K
    assert rows["ADJUST"]["physical_consequence"] is None            # never violated: nothing to measure


def test_supervised_failures_within_k_are_counted_too():
    sup, uns = _pair()
    sup.spec_violations["ADJUST"] = np.array([0, 1, 0, 0])
    sup.failed_after["ADJUST"] = np.array([0, 2, 0, 0])
    assert demo.per_spec(sup, uns, ORDER)["ADJUST"]["supervised_failures_within_k"] == 2


def test_the_table_says_none_measured_with_the_numbers():
    from rich.console import Console

    rows = demo.per_spec(*_pair(), ORDER)
    assert demo.consequence_cell(rows["ROTATE_FC"]) == "0 (0), none measured"
    assert demo.consequence_cell(rows["LIFT_HOLD"]) == "3 (2)"
    assert demo.consequence_cell(rows["ADJUST"]) == "0 (0), not violated"
    summary = {"agents": 4, "n_envs": 4, "failure_window": 100, "per_spec": rows,
               "envs_failed": 0, "unsupervised_envs_failed": 3,
               "physical_failures": dict.fromkeys(demo.FAILURE_KINDS, 0),
               "unsupervised_physical_failures": {"dropped": 4, "force_over_limit": 1, "collision": 0},
               **{k: 0 for k in ("supervised_violations", "unsupervised_violations", "supervised_envs_violating",
                                 "unsupervised_envs_violating", "model_mismatches", "unsupervised_model_mismatches",
                                 "resynchronised", "unsupervised_resynchronised", "blocked", "unsupervised_blocked")},
               **{k: 0.0 for k in ("mismatch_rate", "unsupervised_mismatch_rate", "success_rate",
                                   "unsupervised_success_rate", "completed_rate", "unsupervised_completed_rate")}}
    console = Console(record=True, width=200)
    for t in demo.results_tables(summary):
        console.print(t)
    lines = console.export_text().splitlines()
    row = lambda name: next(ln for ln in lines if f" {name} " in ln)  # noqa: E731
    assert "none measured" in row("ROTATE_FC") and "0 (0)" in row("ROTATE_FC")
    assert "none measured" not in row("LIFT_HOLD") and "3 (2)" in row("LIFT_HOLD")
    assert any("failures within 100 steps (envs)" in ln for ln in lines)
    assert "3 (75.0%)" in row("envs with a physical failure")
    cells = lambda name: [c.strip() for c in row(name).split("│")[1:-1]]  # noqa: E731
    assert cells("failures: dropped") == ["failures: dropped", "0", "4"]
    assert cells("failures: force over limit") == ["failures: force over limit", "0", "1"]
    assert cells("ROTATE_FC") == ["ROTATE_FC", "5", "1", "0 (0), none measured", "0 viol., 0 fail."]


def test_failure_summary_counts_envs_and_kinds():
    m = _outcome({}, {}, {"dropped": [1, 0, 0, 2], "force_over_limit": [0, 0, 1, 1], "collision": [0, 0, 0, 0]})
    assert demo.failure_summary(m) == (3, {"dropped": 3, "force_over_limit": 2, "collision": 0})


def test_gif_shows_failing_envs_first_else_env_0():
    assert demo.gif_envs(np.array([False, False, True, False, True, True])) == [2, 4]
    assert demo.gif_envs(np.array([False, True, False])) == [1, 0]
    assert demo.gif_envs(np.array([False, False])) == [0, 1]
    assert demo.gif_envs(np.array([False])) == [0]


def test_guide_bytes_without_a_guide():
    assert demo.guide_bytes(SimpleNamespace(guide=None)) == 0
    assert demo.guide_bytes(SimpleNamespace(guide={"d": np.zeros(10, np.int32)})) == 40


# --- the GIF's labels -------------------------------------------------------------------------------------------

def _names(agents: int) -> tuple[str, ...]:
    from jaxsim.manipulation import detect
    from symsup.examples.bundled import load_manipulation
    return tuple(e.name for e in load_manipulation(agents, lift_hold=True).events) + detect.channels(agents)


def _overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


@pytest.mark.parametrize("agents", [3, 8])
def test_gif_labels_stay_inside_their_panel_and_do_not_overlap(agents):
    draw = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    font = demo.label_font()
    names = _names(agents)
    lay = demo.panel_layout(draw, font, names)
    longest = sorted(names, key=lambda n: -demo._text_width(draw, n, font))
    head = ["unsupervised · env 1023 · FAILED · DONE", "t = 2.00 s   θ = -0.35 rad"]
    fails = [demo.failure_label(k, 1.25 + j) for j, k in enumerate(demo.FAILURE_KINDS)]
    for events in (longest[:6], longest[:1], []):
        placed = demo.panel_labels(draw, font, lay, head, events, fails)
        boxes = [draw.textbbox(xy, text, font=font) for xy, text, _ in placed]
        assert [t for _, t, c in placed if c == "black"] == head                          # whole, not cut
        assert len(placed) >= 2 + (1 if events else 0) + 1
        assert any(text.startswith("DROPPED at 1.25 s") for _, text, _ in placed)
        assert "  ".join(t for _, t, c in placed if c == "#c00000") == "  ".join(fails)   # all, whole
        for box, (_, text, _) in zip(boxes, placed):
            assert 0 <= box[0] and box[2] <= lay.width and 0 <= box[1] and box[3] <= lay.height, (text, box, lay)
            assert not _overlap(box, lay.scene), (text, box, lay.scene)
        for (a, ta), (b, tb) in itertools.combinations(zip(boxes, (t for _, t, _ in placed)), 2):
            assert not _overlap(a, b), (ta, tb)


def test_wrap_keeps_to_the_width_and_the_line_count():
    draw = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    font = demo.label_font()
    tokens = [f"contact_break_{i}" for i in range(1, 9)]
    lines = demo.wrap(draw, tokens, font, 200, max_lines=2)
    assert len(lines) == 2 and lines[-1].endswith("…")
    assert all(demo._text_width(draw, ln, font) <= 200 for ln in lines)
    assert demo.wrap(draw, tokens[:1], font, 200) == ["contact_break_1"]


def _frames(p: Params, n: int, steps: int, fail_at: dict[int, int]) -> demo.Frame:
    """Frames of ``n`` resting envs; env k drops at step fail_at[k]."""
    from jaxsim.manipulation import model
    q = np.zeros((n, steps, 3 + 2 * p.agents), np.float32)
    q[:, :, 3:] = model.homes(p).reshape(-1)
    failed = np.zeros((n, steps, 3), bool)
    for k, s in fail_at.items():
        failed[k, s, 0] = True
    trace = SimpleNamespace(theta=np.zeros((n, steps), np.float32), event=np.full((n, steps), -1, np.int32),
                            detected=np.zeros((n, steps, 8), np.uint8), q=q,
                            f_n=np.ones((n, steps, p.agents), np.float32))
    return demo.Frame(trace=trace, failed=failed)


def test_gif_marks_the_failure_from_its_step(tmp_path):
    """Synthetic frames, 8 fingers: envs 1 and 2 fail unsupervised (steps 20 and 5); the GIF shows them in rows,
    unsupervised left, and a failed panel's failures band holds red text only from the failure's step on."""
    p = Params(agents=8)
    names = _names(8)
    from jaxsim.manipulation import detect
    n, steps, every = 3, 33, 8
    runs = {"unsupervised": demo.Run(SimpleNamespace(failed=np.array([False, True, True])),
                                     _frames(p, n, steps, {1: 20, 2: 5}), 1.0),
            "supervised": demo.Run(SimpleNamespace(failed=np.zeros(n, bool)), _frames(p, n, steps, {}), 1.0)}
    path = demo._gif(str(tmp_path), names[:-len(detect.channels(8))], detect.channels(8), runs, p, p.timestep,
                     every=every)
    draw, font = ImageDraw.Draw(Image.new("RGB", (1, 1))), demo.label_font()
    lay = demo.panel_layout(draw, font, names)
    title = demo.title_lines(draw, font, 2 * lay.width, lay.margin)
    top = 2 * lay.margin + len(title) * lay.line
    for i, text in enumerate(title):                  # the caption: inside the image, above the panels
        box = draw.textbbox((lay.margin, lay.margin + i * lay.line), text, font=font)
        assert box[0] >= 0 and box[2] <= 2 * lay.width and box[3] <= top, (text, box)
    gif = Image.open(path)
    assert gif.size == (2 * lay.width, top + 2 * lay.height)
    ticks = [0, 8, 16, 24, 32]
    assert gif.n_frames == len(ticks)
    y_fail = lay.text_rows()["failures"][0]

    def red(frame: int, row: int, col: int) -> bool:
        gif.seek(frame)
        img = np.asarray(gif.convert("RGB")).astype(int)
        y = top + row * lay.height
        band = img[y + y_fail: y + lay.height - lay.margin,
                   col * lay.width + lay.margin: (col + 1) * lay.width - lay.margin]
        return bool(((band[..., 0] > 150) & (band[..., 1] < 90) & (band[..., 2] < 90)).any())

    for f, t in enumerate(ticks):
        assert red(f, 0, 0) == (t >= 20), t          # env 1, unsupervised: drops at step 20
        assert red(f, 1, 0) == (t >= 5), t           # env 2: at step 5
        assert not red(f, 0, 1) and not red(f, 1, 1)  # the supervised twins never fail


def test_the_gif_palette_keeps_every_flat_colour_exact():
    """Frames are mapped onto the fixed palette without dithering: each finger colour and ink comes out as
    drawn, and a half blend into the background (an anti-aliased edge) lands within a few units of itself
    (Pillow's palette lookup is coarse), not on a grey or another finger's colour."""
    pal = demo.palette()
    hexes = demo.COLOURS + demo.INKS
    img = Image.new("RGB", (len(hexes), 2))
    rgb = [tuple(int(c[i:i + 2], 16) for i in (1, 3, 5)) for c in hexes]
    for x, c in enumerate(rgb):
        img.putpixel((x, 0), c)
        img.putpixel((x, 1), tuple((a + b) // 2 for a, b in zip(c, (244, 244, 244))))
    out = img.quantize(palette=pal, dither=Image.Dither.NONE).convert("RGB")
    assert [out.getpixel((x, 0)) for x in range(len(hexes))] == rgb
    for x in range(len(rgb)):
        half = np.array(img.getpixel((x, 1)), float)
        assert np.abs(np.array(out.getpixel((x, 1)), float) - half).max() <= 12, hexes[x]
