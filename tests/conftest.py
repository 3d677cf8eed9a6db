"""Shared fixtures. Blender tests run in the real bpy module, never a mock: the whole suite in
Blender 5.0.1 (.venv), the smoke set (-m smoke) also in 4.2, 4.5 and 5.3 (make test-blenders)."""

import importlib.util
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
SHARED_DATA = REPO.parent / "shared" / "data"
EXIT_STATUS = pytest.StashKey[int]()


def pytest_sessionfinish(session, exitstatus):
    session.config.stash[EXIT_STATUS] = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    """After the summary, leave without Blender 4.2's crash at exit (``cli.leave``)."""
    from piano_anim.cli import blender_crashes_at_exit, leave

    if EXIT_STATUS in config.stash and blender_crashes_at_exit():
        leave(config.stash[EXIT_STATUS])


@pytest.fixture(scope="session")
def shared_data():
    if not SHARED_DATA.is_dir():
        pytest.skip(f"shared data not found at {SHARED_DATA}")
    return SHARED_DATA


@pytest.fixture(scope="module")
def ev():
    """scripts/evaluate_performance.py, the evaluator (real bpy)."""
    pytest.importorskip("bpy")
    spec = importlib.util.spec_from_file_location("evaluate_performance", REPO / "scripts" / "evaluate_performance.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture
def bpy_empty():
    """Real bpy with an empty scene (add-ons stay registered, unlike read_factory_settings)."""
    bpy = pytest.importorskip("bpy")
    bpy.ops.wm.read_homefile(use_empty=True)
    return bpy


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """A 2-second two-hand MIDI file, quick to animate."""
    from midi_builder import small_two_hand_piece

    return small_two_hand_piece(tmp_path_factory.mktemp("midi") / "small.mid")


@pytest.fixture(scope="module")
def addon():
    """Real bpy with the add-on enabled as the module ``piano_anim``."""
    bpy = pytest.importorskip("bpy")
    import addon_utils

    was = "piano_anim" in bpy.context.preferences.addons
    addon_utils.enable("piano_anim", default_set=True)
    yield bpy
    if not was:
        addon_utils.disable("piano_anim", default_set=True)
