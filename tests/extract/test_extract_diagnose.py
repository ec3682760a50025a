"""One frame in full (`diagnose`), the extraction record's choices and diagnostics, and messages a
user can act on."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

import jumpcheck
from jumpcheck import extract
from jumpcheck.cli import main
from jumpcheck.documents import extracted_tree, parse
from jumpcheck.errors import JumpcheckError
from jumpcheck.exact.chains import Chain, kink
from jumpcheck.exact.fields import Fold, Lariat, sample
from jumpcheck.extraction import Settings, diagnose
from jumpcheck.writers import write_tree
from tests.helpers import SAMPLES as SAMPLE_DIR


@pytest.fixture(scope="module")
def fold():
    return parse(sample(Fold(), 100, frames=41, noise=1e-4, seed=41))


def test_diagnose_gives_what_a_plot_of_one_frame_needs(fold):
    result = extract(fold)
    frame = 20
    k = int(np.flatnonzero(result.frames == frame)[0])
    out = diagnose(fold, None, frame)
    json.dumps(out)
    assert out["frame"] == frame
    assert out["s0"] == pytest.approx(result.tree["jump"]["s0"][k])
    assert out["s0_dot"] == pytest.approx(result.tree["jump"]["s0_dot"][k])
    assert len(out["nodes"]["s"]) == 100
    assert np.shape(out["nodes"]["X"]) == (100, 3)
    for side in ("plus", "minus"):
        for name, entry in out["sides"][side].items():
            value = np.atleast_1d(result.tree[side][name][k])
            np.testing.assert_allclose(entry["value"], value, rtol=1e-12)
            # the window is where the record says, and its nodes lie beyond the gap
            assert len(entry["nodes"]) == entry["window"]
            s = np.asarray(entry["window_s"])
            beyond = s - out["s0"] if side == "plus" else out["s0"] - s
            assert (beyond > 0).all()
            # the fitted curve starts at s0 with the limit itself (its derivative of the limit's order)
            assert entry["curve_s"][0] == pytest.approx(out["s0"])
            np.testing.assert_allclose(entry["curve"][0], entry["value"], rtol=1e-9, atol=1e-12)
            assert np.linalg.norm(entry["delta"]) == pytest.approx(
                np.sqrt(sum(entry[p] ** 2 for p in ("noise", "truncation", "plateau", "time", "track"))),
                rel=1e-9,
            )
            scan = entry["scan"]
            assert len(scan["chosen"]) == len(scan["gap"]) == len(scan["reference"])
            at = scan["gap"].index(entry["gap"])
            np.testing.assert_allclose(scan["chosen"][at], entry["value"], rtol=1e-9)


def test_diagnose_says_which_frames_it_can_show(fold):
    with pytest.raises(JumpcheckError, match=r"outside the record \(frames 0 to 40\)"):
        diagnose(fold, None, 41)
    with pytest.raises(JumpcheckError, match="was not extracted"):
        diagnose(fold, Settings(frames=slice(0, 10)), 30)
    with pytest.raises(JumpcheckError, match="expected a frame index"):
        diagnose(fold, None, 2.5)


def test_the_record_says_what_was_chosen_and_why():
    result = extract(parse(sample(Lariat(), 100, frames=70, noise=1e-4, seed=42)), Settings(block=16))
    for side in ("plus", "minus"):
        record = result.info["adaptive"][side]["X_s"]
        blocks = len(record["frames"])
        assert blocks == 4
        for key in (
            "gap",
            "window",
            "degree",
            "noise",
            "truncation",
            "plateau",
            "time",
            "settled",
            "dominant",
        ):
            assert len(record[key]) == blocks
        assert record["frames"][0][0] == int(result.frames[0])
        assert record["frames"][-1][1] == int(result.frames[-1])
        assert set(record["dominant"]) <= {"noise", "truncation", "plateau"}
    assert result.info["settings"]["block"] == 16
    assert result.info["diagnostics"] == {"settled": True, "messages": []}


@pytest.fixture(scope="module")
def cornered():
    """A second kink about 15 links behind the first: the windows have too little room to settle."""
    run = kink(Chain(n_links=160, length=1.6, mu=0.08), turn=(0.04, -0.3), track="exact", frames=120, seed=43)
    return extracted_tree(parse(run.tree), "cornered.npz")


def test_limits_that_do_not_settle_are_reported_with_what_would_help(cornered):
    diagnostics = cornered["extraction"]["diagnostics"]
    assert diagnostics["settled"] is False
    text = " ".join(diagnostics["messages"])
    assert "minus" in text
    assert "no plateau" in text
    assert "--gap" in text
    assert "second corner" in text


@pytest.mark.parametrize("container", ["memory", ".npz", ".json"])
def test_the_text_report_prints_the_diagnostics_under_the_extraction_line(tmp_path, cornered, container):
    messages = cornered["extraction"]["diagnostics"]["messages"]
    assert messages
    source = cornered
    if container != "memory":
        source = tmp_path / f"cornered{container}"
        write_tree(cornered, source)
    report = jumpcheck.check(source)
    lines = str(report).splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("  extracted from raw fields: "))
    assert lines[at + 1 : at + 1 + len(messages)] == [f"    {m}" for m in messages]
    assert not lines[at + 1 + len(messages)].startswith("    ")
    # and the JSON report keeps them
    assert report.to_dict()["cases"][0]["extraction"]["diagnostics"]["messages"] == messages
    assert "a second corner bounds the windows" in lines[at + 1]


def invoke(*args):
    return CliRunner().invoke(main, list(args))


FOLD = str(SAMPLE_DIR / "fields-string-fold.npz")


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--frames", "5:3"], "frames: the range 5:3 selects no frame (the record has 41 frames, 0 to 40)"),
        (["--frames", "50:"], "frames: the range 50: selects no frame"),
        (["--window", "200", "--gap", "3", "--degree", "2"], "gap 3 + window 200 nodes do not fit"),
        (["--window", "2"], "window: must be at least degree + 2 = 3 nodes (the lowest candidate degree)"),
        (["--block", "2"], "block: must be at least 4 frames, got 2"),
    ],
)
def test_messages_say_what_is_wrong(args, words):
    if args[0] == "--block":
        with pytest.raises(JumpcheckError) as info:
            Settings(block=2).resolve("string")
        assert words in str(info.value)
        return
    result = invoke("extract", FOLD, *args)
    assert result.exit_code == 2
    assert words in result.output
    assert "np." not in result.output
    assert "settings {" not in result.output


def test_numbers_in_messages_are_plain():
    with pytest.raises(JumpcheckError) as info:
        Settings(gap=np.int64(-2)).resolve("string")
    assert "got -2" in info.value.message
    with pytest.raises(JumpcheckError) as info:
        Settings(window=np.float64(3.5)).resolve("string")
    assert "got 3.5" in info.value.message


@pytest.mark.parametrize(
    ("edit", "shown"),
    [
        ({"settings": 3}, "11 of 25 frames used"),
        ({"frames": [1, 2]}, "degree adaptive"),
        ({"diagnostics": {"messages": [1, "a hint", None]}}, "    a hint"),
        ({"diagnostics": "settled"}, "degree adaptive"),
    ],
)
def test_a_hand_edited_extraction_record_is_shown_as_far_as_it_goes(edit, shown):
    tree = extracted_tree(parse(sample(Lariat(), 50, frames=25, X_t=False)), "x")
    tree["extraction"].update(edit)
    text = str(jumpcheck.check(tree))
    assert shown in text
