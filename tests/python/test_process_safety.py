"""What a long-running process does to rangefuse: fork, interpreter exit, saved state, floods.

Each case runs in a child interpreter (subprocess) where a failure is a hang
or an abort, so that the test sees it as a return code or a time-out instead
of taking pytest down with it.
"""

import pickle
import subprocess
import sys
import textwrap
from collections import deque
from types import SimpleNamespace

import numpy as np
import pytest

import rangefuse as rf

CHILD_SECONDS = 120


def run_child(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=CHILD_SECONDS)  # fmt: skip


# --- fork while another thread is inside an update -----------------------------

FORK_WHILE_UPDATING = """
import os, threading, time
from types import SimpleNamespace
import numpy as np
import rangefuse as rf

tracker = rf.Tracker()
xy = np.random.default_rng(0).uniform(0, 50, (200, 2))

def update(t):
    if {compiled}:
        tracker._core.update(xy + 0.01 * t, None, t, 0.25)
    else:
        tracker.update(SimpleNamespace(xy=xy + 0.01 * t, valid=np.ones(len(xy), bool), cov=None, t=t,
                                       track_id=None))

stop = False
def updates():
    t = 0.0
    while not stop:
        t += 0.1
        update(t)

threading.Thread(target=updates, daemon=True).start()
time.sleep(0.2)
hung = 0
for _ in range({forks}):
    pid = os.fork()
    if pid == 0:
        update(1e6)  # the child's own update of the tracker the other thread was inside
        os._exit(0)
    deadline = time.monotonic() + 10
    while not os.waitpid(pid, os.WNOHANG)[0]:
        if time.monotonic() > deadline:
            hung += 1
            os.kill(pid, 9)
            os.waitpid(pid, 0)
            break
        time.sleep(0.005)
stop = True
print("hung", hung)
"""


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="fork is POSIX")
@pytest.mark.parametrize("compiled", [True, False], ids=["compiled tracker", "Python Tracker"])
def test_a_child_forked_while_another_thread_updates_can_update(compiled):
    """Before the fork handlers, 6 of 40 children hung (the compiled tracker's mutex) and 5 of 5 (the
    Python Tracker's lock): fork copied the lock as the other thread held it."""
    result = run_child(FORK_WHILE_UPDATING.format(compiled=compiled, forks=20))
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["hung", "0"]


# --- interpreter exit while a daemon thread is inside rangefuse ------------------

EXIT_WHILE_COMPUTING = """
import threading, time
import numpy as np
import rangefuse as rf

depth = np.random.default_rng(0).uniform(1, 10, (1080, 1920))
boxes = np.tile([[100.0, 100.0, 400.0, 900.0]], (200, 1))
tracker = rf.Tracker()
xy = np.random.default_rng(1).uniform(0, 50, (200, 2))

def ranging():
    while True:
        rf.box_depth(depth, boxes, "median")  # the GIL released around the pool's loop

def tracking():
    t = 0.0
    while True:
        t += 0.1
        tracker._core.update(xy, None, t, 0.25)

for target in (ranging, ranging, tracking):
    threading.Thread(target=target, daemon=True).start()
time.sleep(0.3)
"""


def test_the_interpreter_exits_cleanly_with_daemon_threads_inside_rangefuse():
    """Before: SIGABRT ("terminate called without an active exception") in 10 of 10 exits, as the thread
    that took the GIL back at exit was ended by a forced unwind through a noexcept destructor."""
    for _ in range(5):
        result = run_child(EXIT_WHILE_COMPUTING)
        assert result.returncode == 0, result.stderr
        assert "terminate" not in result.stderr


# --- saved tracker states: every field checked, sizes before allocation --------


def saved_tracker(keep_history=1000):
    tracker = rf.Tracker(keep_history=keep_history)
    for k in range(4):
        xy = np.array([[5.0, 0.0], [8.0, 1.0]]) + 0.1 * k
        tracker.update(SimpleNamespace(xy=xy, valid=np.ones(2, bool), cov=None, t=0.1 * k, track_id=None))
    return tracker


def core_state():
    return list(saved_tracker()._core.__getstate__())


def restore_core(state):
    core = saved_tracker()._core
    type(core).__new__(type(core)).__setstate__(tuple(state))


class Huge:
    """A sequence that claims 10^12 items and cannot be read: only its length may be asked."""

    def __len__(self):
        return 10**12

    def __array__(self, *args, **kwargs):
        raise AssertionError("read before its length was checked")

    def __iter__(self):
        raise AssertionError("read before its length was checked")


def with_array(index, edit):
    def change(state):
        value = np.array(state[index], dtype=float)
        edit(value)
        state[index] = value

    return change


def replaced(index, value):
    def change(state):
        state[index] = value

    return change


def history_replaced(k, t=None, xy=None, state=None, track_id=None):
    def change(s):
        rows = list(s[11])
        old = rows[k]
        rows[k] = (old[0] if track_id is None else track_id, old[1] if state is None else state,
                   old[2] if t is None else t, old[3] if xy is None else xy)  # fmt: skip
        s[11] = rows

    return change


HOSTILE_CORE_STATES = {
    "NaN position": with_array(9, lambda x: x.__setitem__((0, 0), np.nan)),
    "inf velocity": with_array(9, lambda x: x.__setitem__((1, 3), np.inf)),
    "NaN covariance": with_array(10, lambda p: p.__setitem__((0, 1, 1), np.nan)),
    "negative variance": with_array(10, lambda p: p.__setitem__((0, 0, 0), -1.0)),
    "not symmetric": with_array(10, lambda p: p.__setitem__((0, 0, 1), p[0, 0, 1] + 0.1 * p[0, 0, 0])),
    "not positive definite": with_array(
        10, lambda p: p.__setitem__((0, slice(0, 2), slice(0, 2)), [[1.0, 2.0], [2.0, 1.0]])
    ),  # fmt: skip
    "NaN IMM model": with_array(15, lambda m: m.__setitem__((0, 1, 2), np.nan)),
    "IMM model not positive definite": with_array(16, lambda m: m.__setitem__((0, 0, 0, 0), 0.0)),
    "state 7": with_array(6, lambda s: s.__setitem__(0, 7)),
    "negative hits": with_array(7, lambda s: s.__setitem__(0, -1)),
    "a history of a track that is not live": history_replaced(0, track_id=999),
    "a history longer than keep_history": history_replaced(0, t=np.arange(2000.0), xy=np.zeros((2000, 2))),
    "a history of 10^12 points": history_replaced(0, t=Huge(), xy=Huge()),
    "a history with NaN times": history_replaced(0, t=np.array([0.0, np.nan, 0.2, 0.3])),
    "a history in no time order": history_replaced(0, t=np.array([0.3, 0.2, 0.1, 0.0])),
    "a history's state 9": history_replaced(0, state=9),
    "10^12 tracks": replaced(5, Huge()),
    "1100 tracks": replaced(5, np.arange(1100)),
    "strings for positions": replaced(9, "abc"),
    "a string for the options": replaced(1, "options"),
    "a string for the clock": replaced(4, ("now", True, 5)),
    "None for the histories": replaced(11, None),
    "a list for the noise sources' scale": replaced(14, [(0, 1, 0.0, 0.0, 0.0, 0.0, 2.0, [1], 1.0)]),
}


@pytest.mark.parametrize("change", HOSTILE_CORE_STATES.values(), ids=HOSTILE_CORE_STATES.keys())
def test_a_hostile_compiled_tracker_state_is_a_value_error(change):
    """Before: NaN, inf and non-PD estimates were accepted (a NaN IMM state then lost its track), a history
    of 2·10^7 points took 2.2 GB with keep_history=1000, histories of tracks that do not exist were kept,
    10^6 tracks were refused only after +542 MB, and values of the wrong type raised RuntimeError."""
    state = core_state()
    change(state)
    with pytest.raises(ValueError, match="tracker state"):
        restore_core(state)


def test_the_untouched_state_restores():
    """The reference for the hostile cases: the same state, unchanged, loads and continues identically."""
    tracker = saved_tracker()
    copy = pickle.loads(pickle.dumps(tracker))
    obs = [SimpleNamespace(xy=np.array([[5.5, 0.1], [8.4, 1.2]]), valid=np.ones(2, bool), cov=None, t=0.5,
                           track_id=None) for _ in range(2)]  # fmt: skip
    assert tracker.update(obs[0]).tolist() == copy.update(obs[1]).tolist()
    assert [t.position.tolist() for t in tracker.active()] == [t.position.tolist() for t in copy.active()]


HOSTILE_PYTHON_STATES = {
    "a string for gate": ("gate", "0.9"),
    "gate 2": ("gate", 2.0),
    "NaN measurement_sigma": ("measurement_sigma", float("nan")),
    "an integer for on_finished": ("on_finished", 5),
    "a list for _core": ("_core", []),
    "an unbounded finished deque": ("_finished", deque()),
    "a finished track that is not one": ("_finished", deque([1], maxlen=5)),
    "inf last time": ("_last_time", float("inf")),
    "a negative frame count": ("_frame", -1),
    "a count as a string": ("n_init", "3"),
}


@pytest.mark.parametrize(("name", "value"), HOSTILE_PYTHON_STATES.values(), ids=HOSTILE_PYTHON_STATES.keys())
def test_a_hostile_python_tracker_state_is_refused(name, value):
    """Before: Tracker.__setstate__(dict) took any dict as it was."""
    state = saved_tracker().__getstate__()
    state[name] = value
    with pytest.raises(ValueError, match="Tracker state"):
        rf.Tracker.__new__(rf.Tracker).__setstate__(state)


@pytest.mark.parametrize("state", [None, [], {"gate": 0.5}, {**saved_tracker().__getstate__(), "extra": 1}],
                         ids=["None", "a list", "a dict of one setting", "an unknown attribute"])  # fmt: skip
def test_a_state_that_is_no_saved_tracker_is_refused(state):
    with pytest.raises((TypeError, ValueError), match="Tracker state"):
        rf.Tracker.__new__(rf.Tracker).__setstate__(state)


# --- floods of late data ---------------------------------------------------------

LATE_FLOOD = """
import resource, sys
from types import SimpleNamespace
import numpy as np
import rangefuse as rf

tracker = rf.Tracker(max_delay=0.5)
obs = lambda t: SimpleNamespace(xy=np.array([[5.0, 1.0]]), valid=np.ones(1, bool), cov=None, t=t, track_id=None)
tracker.update(obs(100.0))
for k in range(1000):  # the warnings machinery and the allocator at their working size
    tracker.update(obs(float(k) / 1000))
before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
for k in range({late}):
    tracker.update(obs(1.0 + k / {late}))  # each one 99 s late: refused
after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(tracker.refused_updates, (after - before) / 1024)
"""


def test_a_flood_of_late_updates_is_counted_not_printed():
    """10^5 updates older than max_delay: before, each printed its own warning (10^6 of them wrote 340 MB
    to stderr and grew memory from 45 to 701 MB). Now the 1st, 10th, 100th, ... warn and
    refused_updates counts them all: stderr under 1 MB, memory under +50 MB (the issue's bounds)."""
    late = 100_000
    result = run_child(LATE_FLOOD.format(late=late))
    assert result.returncode == 0, result.stderr
    refused, grown_mb = result.stdout.split()
    assert int(refused) == late + 1000
    assert len(result.stderr.encode()) < 1_000_000
    assert float(grown_mb) < 50
    assert result.stderr.count("RuntimeWarning") <= 7  # 1, 10, ..., 10^5 (and 1000 + 10^5 is none of them)


# --- error types of the outside probe's cases ------------------------------------


def test_a_ground_plane_given_a_number_for_its_mount_is_a_type_error():
    """Before: AttributeError ('float' object has no attribute 'z')."""
    with pytest.raises(TypeError, match="mount must be an rf.Mount"):
        rf.GroundPlane(1.0)


@pytest.mark.parametrize("rangers", [[1, 2], [rf.SizePrior(), "DepthMap"], 5, "SizePrior"])
def test_a_fusion_of_things_that_are_no_rangers_is_a_type_error(rangers):
    """Before: Fusion([1, 2]) was accepted and failed only in process()."""
    with pytest.raises(TypeError, match="Fusion"):
        rf.Fusion(rangers)


@pytest.mark.parametrize("depth", [5.0, np.ones(3), np.ones((4, 4, 2))], ids=["a number", "1-D", "3-D"])
def test_a_depth_that_is_no_map_is_a_value_error(depth):
    """Before: process(detections=[[0, 0, 10, 10]], depth=5.0) raised IndexError."""
    pipeline = rf.Pipeline(rf.PinholeCamera.from_fov(640, 480, 60), rf.DepthMap())
    with pytest.raises(ValueError, match="depth must be a 2-D"):
        pipeline.process(detections=[[0, 0, 10, 10]], depth=depth)


@pytest.mark.parametrize("callback", [5, "print", [print]])
def test_a_tracker_callback_that_cannot_be_called_is_a_type_error(callback):
    """Before: Tracker(on_finished=5) was accepted and failed at the first finished track."""
    with pytest.raises(TypeError, match="on_finished"):
        rf.Tracker(on_finished=callback)


# --- pickling mid-stream: a late update after unpickling ----------------------


def walker_frames(count, seed=0):
    rng = np.random.default_rng(seed)
    start = rng.uniform([4, -3], [12, 3], (5, 2))
    for k in range(count):
        xy = start + [0.1 * k, 0.05 * k] + rng.normal(0, 0.05, (5, 2))
        yield SimpleNamespace(xy=xy, valid=np.ones(5, bool), cov=np.tile(np.eye(2) * 0.01, (5, 1, 1)), t=0.1 * k,
                              track_id=None)  # fmt: skip


def walked_tracker():
    """A tracker after 6 frames of 5 walkers, keeping its updates for late ones (max_delay 0.5 s)."""
    tracker = rf.Tracker(max_delay=0.5)
    for obs in walker_frames(6):
        tracker.update(obs)
    return tracker


@pytest.mark.parametrize("imm", [True, False], ids=["IMM", "one model"])
def test_a_late_update_after_unpickling_is_re_filtered_as_the_original_does(imm):
    """Before: the copy had no kept updates, so it refused a late update that the original re-filtered, and the
    two diverged. The reference is the original tracker itself, fed the same late update."""
    original = rf.Tracker(max_delay=0.5, manoeuvre_sigma=10.0 if imm else 0.0)
    frames = list(walker_frames(12))
    for obs in frames[:10]:
        original.update(obs)
    copy = pickle.loads(pickle.dumps(original))
    late = SimpleNamespace(**{**vars(frames[10]), "t": 0.85})  # between the frames at 0.8 and 0.9
    ids = [tracker.update(SimpleNamespace(**vars(late))).tolist() for tracker in (original, copy)]
    assert ids[0] == ids[1] and original.late_updates == copy.late_updates == 1
    assert copy.refused_updates == 0
    for obs in frames[11:]:
        same_frame = [SimpleNamespace(**vars(obs)) for _ in range(2)]
        assert original.update(same_frame[0]).tolist() == copy.update(same_frame[1]).tolist()
    a, b = original.active(), copy.active()
    assert [t.id for t in a] == [t.id for t in b]
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x.position, y.position)
        np.testing.assert_array_equal(x.position_cov, y.position_cov)


def test_kept_updates_that_do_not_replay_to_the_saved_state_warn_and_load_the_state():
    tracker = walked_tracker()
    state = list(tracker._core.__getstate__())
    clock, records, noise, frames = state[22]
    t, z = frames[-1]
    z = np.array(z)
    z[:, 0] += 3.0  # a kept update that is not the one the saved state came from
    state[22] = (clock, records, noise, [*frames[:-1], (t, z)])
    with pytest.warns(RuntimeWarning, match="did not replay"):
        core = type(tracker._core).__new__(type(tracker._core))
        core.__setstate__(tuple(state))
    restored = [(v.tolist()) for v in core.tracks()[2]]
    assert restored == [v.tolist() for v in tracker._core.tracks()[2]]  # the saved state, as it was


def test_a_hostile_kept_update_is_a_value_error():
    tracker = walked_tracker()
    good = list(tracker._core.__getstate__())
    clock, records, noise, frames = good[22]
    for bad_frames in ([(0.5, np.zeros((3, 15)))], [(0.5, Huge())], [(0.5, np.zeros((1, 16)))] * 20):
        state = [*good[:22], (clock, records, noise, bad_frames)]
        with pytest.raises(ValueError, match="tracker state"):
            restore_core(state)


def test_a_version_6_state_without_kept_updates_still_loads():
    tracker = walked_tracker()
    state = tracker._core.__getstate__()
    assert state[0] == 7
    core = type(tracker._core).__new__(type(tracker._core))
    core.__setstate__((6, *state[1:22]))
    np.testing.assert_array_equal(core.tracks()[2], tracker._core.tracks()[2])
