"""docs/guide.md's structure, without running anything: every number it quotes from a run is
marked with a key that validation/guide.py knows (and every key the script knows is marked),
every image it shows exists, it names the checkpoint railslosh writes, and every `railslosh`
command in it names an example file that exists. The numbers themselves are checked against
fresh runs by ``python validation/guide.py --check``."""

import re
import shlex
from pathlib import Path

import pytest
from conftest import load_validation

ROOT = Path(__file__).resolve().parents[1]
GUIDE = (ROOT / "docs" / "guide.md").read_text()


SCRIPT = load_validation("guide")
MARKED = SCRIPT.guide_numbers(GUIDE)


def test_every_marked_number_has_a_known_key():
    assert MARKED, "docs/guide.md marks no numbers"
    unknown = sorted({k for k, _ in MARKED} - set(SCRIPT.NUMBERS))
    assert not unknown, f"docs/guide.md marks keys validation/guide.py does not know: {unknown}"


def test_every_key_is_marked_once_and_holds_a_number():
    keys = [k for k, _ in MARKED]
    assert sorted(keys) == sorted(SCRIPT.NUMBERS), "marked keys and validation/guide.py's keys differ"
    for key, text in MARKED:
        value, _ = SCRIPT._parse(text)  # raises on a marker that holds no number
        assert value == value, key


def test_no_marker_is_left_open():
    assert GUIDE.count("<!-- guide:") == GUIDE.count("<!-- /guide -->") == len(MARKED)


def test_script_keys_name_its_runs():
    runs = {r.name for rs in SCRIPT.CASES.values() for r in rs}
    assert {n.run for n in SCRIPT.NUMBERS.values()} <= runs
    for run, _ in SCRIPT.IMAGES.values():
        assert run in runs
    for rs in SCRIPT.CASES.values():
        for r in rs:
            assert (ROOT / "examples" / f"{r.example}.toml").is_file(), r.example


@pytest.mark.parametrize("image", re.findall(r"!\[[^\]]*\]\(([^)]+)\)", GUIDE) or ["(none)"])
def test_every_image_exists(image):
    assert (ROOT / "docs" / image).is_file(), f"docs/guide.md shows {image}, which does not exist"


def test_images_the_script_writes_are_the_ones_shown():
    shown = {Path(p).name for p in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", GUIDE)}
    assert set(SCRIPT.IMAGES) <= shown


def test_checkpoint_name_is_the_current_one():
    from railslosh.io.checkpoint import FILENAME

    assert "checkpoint.pkl" not in GUIDE
    assert FILENAME in GUIDE


def _commands():
    """Every `railslosh ...` command of the guide: in code spans and in bash/comment lines."""
    cmds = re.findall(r"`(railslosh [^`]+)`", GUIDE)
    for line in GUIDE.splitlines():
        m = re.search(r"(?:^|#\s*\w*:?\s*)(railslosh (?:run|modes|sweep) \S.*)$", line.strip())
        if m and "`" not in m.group(1):
            cmds.append(m.group(1).split("  #")[0])
    return cmds


def test_every_command_names_an_existing_example():
    cmds = _commands()
    assert len(cmds) >= 5, cmds
    for cmd in cmds:
        words = shlex.split(cmd)
        if words[1] not in ("run", "modes", "sweep") or len(words) == 2 or words[2] == "SCENARIO":
            continue  # another command, a command named in the text, or the placeholder SCENARIO
        files = [w for w in words if w.endswith(".toml")]
        assert files, f"{cmd!r} names no scenario file"
        for f in files:
            assert (ROOT / f).is_file(), f"docs/guide.md: {cmd!r} names {f}, which does not exist"
