# SPDX-License-Identifier: MIT
"""pggpm.train: the library's experiment from a config dict gives the run directory the C++
app writes for the same configuration, row for row; its progress reaches a callable; a run
stopped from the callable or by Ctrl-C resumes to the rows of an uninterrupted one."""

import csv
import json
import os
import signal
import threading

import pytest

import pggpm

# Two short runs (PGGPM and DDPG, one seed, two episodes of Pendulum-v1): about 10 s.
CONFIG = {"algo": "both", "seeds": "0", "episodes": 2}


def without_wall_times(value):
    """A summary without its wall-clock fields."""
    if isinstance(value, dict):
        return {k: without_wall_times(v) for k, v in value.items() if "wall" not in k}
    if isinstance(value, list):
        return [without_wall_times(v) for v in value]
    return value


def rows(directory):
    """episodes.csv without its wall_seconds column (the only one that may differ)."""
    with open(directory / "episodes.csv", newline="") as f:
        table = list(csv.reader(f))
    drop = table[0].index("wall_seconds")
    return [[cell for i, cell in enumerate(row) if i != drop] for row in table]


def pggpm_rows(directory):
    """rows() of the PGGPM runs only (with the header)."""
    return [row for row in rows(directory) if row[0] in ("algorithm", "pggpm")]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("train") / "py"
    lines = []
    summary = pggpm.train(CONFIG, out=out, jobs=2, checkpoint_every=1,
                          progress=lambda text, final: lines.append((text, final)))
    return out, summary, lines


def test_outputs_equal_the_apps(trained, train_pendulum, tmp_path):
    out, summary, _ = trained
    config = tmp_path / "config.json"
    config.write_text(json.dumps(CONFIG))
    train_pendulum("--config", config, "--out", tmp_path / "cpp", "--jobs", 2, "--plot", "false")
    assert (out / "config.json").read_bytes() == (tmp_path / "cpp/config.json").read_bytes()
    assert rows(out) == rows(tmp_path / "cpp")
    assert len(rows(out)) == 1 + 2 * 2  # header, two runs of two episodes
    app = json.loads((tmp_path / "cpp/summary.json").read_text())
    for key in ("algorithms", "threshold", "ratios"):
        assert without_wall_times(summary[key]) == without_wall_times(app[key])
    assert summary["failed"] == []


def test_summary_is_summary_json(trained):
    out, summary, _ = trained
    written = json.loads((out / "summary.json").read_text())
    assert {k: v for k, v in summary.items() if k not in ("failed", "out")} == written
    assert (out / "policies/pggpm-seed0.pggpm").is_file()
    policy = pggpm.FrozenPolicy.load(out / "policies/pggpm-seed0.pggpm")
    assert policy.act([1.0, 0.0, 0.0]).shape == (1,)


def test_progress_reaches_the_callable(trained):
    _, _, lines = trained
    live = [text for text, final in lines if not final]
    kept = [text for text, final in lines if final]
    assert any("pggpm/seed 0  ep 1/2" in text for text in live)
    assert sum("seed 0" in text for text in kept) == 2  # each run's last line stays
    assert all(isinstance(text, str) for text, _ in lines)


def test_a_run_stopped_by_the_callable_resumes_to_the_same_rows(trained, tmp_path):
    out, _, _ = trained
    config = dict(CONFIG, algo="pggpm")
    stopped = tmp_path / "stopped"

    def stop_after_the_first_episode(text, final):
        if "ep 1/2" in text:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        pggpm.train(config, out=stopped, jobs=1, checkpoint_every=1, progress=stop_after_the_first_episode)
    assert not (stopped / "episodes.csv").exists()
    assert (stopped / "checkpoints/pggpm-seed0.ckpt").is_file()
    pggpm.train(config, out=stopped, jobs=1, checkpoint_every=1, resume=True, progress=False)
    assert rows(stopped) == pggpm_rows(out)


@pytest.fixture
def ctrl_c_after():
    """ctrl_c_after(text) is a progress callable that presses Ctrl-C once, on the first line
    containing `text`, and returns only when the main thread has handled it (and so has asked
    the runs to stop): the stop comes at that line, not at a time chance picks."""
    handled = threading.Event()

    def on_sigint(signum, frame):
        handled.set()
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, on_sigint)

    def make(text):
        def progress(line, final):
            if text in line and not handled.is_set():
                os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C: Python handles it on the main thread
                assert handled.wait(timeout=60)
        return progress

    yield make
    signal.signal(signal.SIGINT, previous)


@pytest.mark.parametrize("line, says, checkpointed",
                         [("ep 1/2", "resume=True", True), ("ep 2/2", "is complete", False)],
                         ids=["during the run", "after its last episode"])
def test_ctrl_c_checkpoints_or_says_the_outputs_are_complete(trained, tmp_path, ctrl_c_after, line, says,
                                                              checkpointed):
    # During the run: it stops after its episode, checkpoints, and resume=True continues to
    # the rows of an uninterrupted run. After its last episode: it has finished, and says so.
    out, _, _ = trained
    config = dict(CONFIG, algo="pggpm")
    run = tmp_path / "run"
    with pytest.raises(KeyboardInterrupt, match=says):
        pggpm.train(config, out=run, jobs=1, checkpoint_every=1, progress=ctrl_c_after(line))
    assert (run / "checkpoints/pggpm-seed0.ckpt").is_file() == checkpointed
    assert (run / "policies/pggpm-seed0.pggpm").is_file() == (not checkpointed)
    if checkpointed:
        pggpm.train(config, out=run, jobs=1, checkpoint_every=1, resume=True, progress=False)
    assert rows(run) == pggpm_rows(out)


def test_defaults_and_infinities_round_trip(tmp_path):
    # A float infinity is config.json's "inf"; keys left out keep the environment's defaults.
    out = tmp_path / "mc"
    config = {"env": "mountain_car", "algo": "ddpg", "seeds": "0", "episodes": 1, "steps": 999,
              "optimism_cap": float("inf"), "actor_hidden": [8, 8], "critic_hidden": [8, 8]}
    summary = pggpm.train(config, out=out, progress=False)
    written = json.loads((out / "config.json").read_text())
    assert written["optimism_cap"] == "inf"
    assert written["exploration.noise"] == "ou"  # the mountain car's preset, not the pendulum's
    assert written["actor_hidden"] == [8, 8]
    assert summary["failed"] == []


class Stream:
    """A text stream that says whether it is a terminal."""

    def __init__(self, terminal):
        self.text, self.terminal = "", terminal

    def write(self, text):
        self.text += text

    def flush(self):
        pass

    def isatty(self):
        return self.terminal


def test_the_display_redraws_on_a_terminal_and_keeps_only_final_lines_elsewhere():
    lines = [("run a  ep 1/2", False), ("run a  ep 2/2", False), ("run a done", True), ("b", False)]
    terminal, log = Stream(True), Stream(False)
    for display in (pggpm.progress.Display(terminal), pggpm.progress.Display(log)):
        for text, final in lines:
            display(text, final)
        display.close()
    assert terminal.text == "\rrun a  ep 1/2\rrun a  ep 2/2\rrun a done   \n\rb\n"
    assert log.text == "run a done\n"
