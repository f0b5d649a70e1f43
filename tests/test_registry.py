"""One set of checks run over every task of the registry (snakelab.tasks.registry).

Save/load round trip, the train command, the shipped network, an evaluation reproducible with
a seed, bad parameters that name themselves: written once here, run for each registered task
(as dm_control's ``suite_test.py`` and Gymnasium's ``tests/envs/test_envs.py`` do). Each task's
own short evaluation comes from the ``task_probe`` fixture in ``conftest.py``.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import math
import typing

import numpy as np
import pytest

from snakelab.tasks import registry

TASKS = registry.names()


@pytest.fixture(params=TASKS)
def entry(request):
    return registry.get(request.param)


def test_the_thesis_tasks_are_registered_with_one_spelling():
    assert TASKS[:3] == ("tracking", "avoidance", "wall-following")
    for e in registry.entries():
        assert e.name == e.name.lower() and " " not in e.name
        assert e.section.startswith("§") and e.summary.startswith(e.name)
        assert registry.get(e.name) is e
    assert registry.get("wall following") is registry.get("wall-following")      # old files
    with pytest.raises(ValueError, match="task must be one of tracking, avoidance"):
        registry.get("walls")


def test_every_entry_point_resolves(entry):
    from snakelab.tasks.runner import Task

    for field in ("params", "task", "network", "stack", "baselines", "train", "evaluate",
                  "summarize", "sweep"):
        assert entry.resolve(field) is not None, field
    assert issubclass(entry.resolve("task"), Task)
    assert dataclasses.is_dataclass(entry.resolve("params"))
    spec = entry.resolve("sweep")()
    assert set(spec.headline) <= set(spec.metrics)
    assert spec.build(spec.defaults()) is not None
    assert entry.shipped_path().name == entry.shipped


def test_a_bad_entry_point_is_a_clear_error():
    with pytest.raises(ValueError, match="package.module:attribute"):
        registry.resolve("snakelab.tasks")
    with pytest.raises(ValueError, match="names nothing"):
        registry.resolve("snakelab.tasks:no_such_thing")


def test_save_load_round_trip_and_bad_files(entry, tmp_path):
    net = entry.resolve("network")(2)
    path = tmp_path / "net.npz"
    entry.save(path, net, seed=2, command=f"snakelab train {entry.name} --seed 2",
               extra={"steps": 0})
    assert [p.name for p in tmp_path.iterdir()] == ["net.npz"]      # no temporary file left
    back, meta = entry.load(path)
    assert type(back) is type(net) and not back.plastic
    np.testing.assert_array_equal(back.weights, net.weights)
    assert back.stdp == net.stdp
    assert meta["task"] == entry.name and meta["seed"] == 2 and meta["steps"] == 0
    assert meta["command"] == f"snakelab train {entry.name} --seed 2"
    assert entry.load(path, plastic=True)[0].plastic
    # a network of another task, a missing, a foreign and a damaged file
    other = next(e for e in registry.entries() if e.name != entry.name)
    with pytest.raises(ValueError, match=f"task '{entry.name}', not '{other.name}'"):
        other.load(path)
    with pytest.raises(FileNotFoundError, match="path"):
        entry.load(tmp_path / "missing.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip file")
    with pytest.raises(ValueError, match="not a readable"):
        entry.load(tmp_path / "junk.npz")
    np.savez(tmp_path / "other.npz", weights=np.zeros((3, 2)))
    with pytest.raises(ValueError, match="not a readable"):
        entry.load(tmp_path / "other.npz")
    with np.load(path) as f:
        arrays = dict(f)
    m = json.loads(str(arrays["meta"]))
    np.savez(tmp_path / "v99.npz", **{**arrays, "meta": np.array(json.dumps({**m, "version": 99}))})
    with pytest.raises(ValueError, match="format version 99; this snakelab reads version 1"):
        entry.load(tmp_path / "v99.npz")
    np.savez(tmp_path / "w.npz", **{**arrays, "weights": np.zeros((1, 2))})
    with pytest.raises(ValueError, match=r"damaged: weights of shape \(1, 2\)"):
        entry.load(tmp_path / "w.npz")


def test_the_train_command_writes_what_the_training_makes(entry, tmp_path, capsys,
                                                          task_train_steps):
    from snakelab.cli import main

    steps = task_train_steps[entry.name]
    out = tmp_path / "sub" / "net.npz"
    argv = ["train", entry.name, "--steps", str(steps), "--seed", "4", "--out", str(out),
            "--no-progress"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert f"network written to {out}" in printed and f"trained {steps} steps" in printed
    net, meta = entry.load(out)
    assert meta["seed"] == 4 and meta["steps"] == steps and meta["task"] == entry.name
    assert meta["command"] == "snakelab " + " ".join(argv)
    direct = entry.resolve("train")(steps, seed=4)
    np.testing.assert_array_equal(net.weights, direct.network.weights)
    assert main(["train", entry.name, "--steps", "0", "--out", str(out)]) == 2
    assert "--steps" in capsys.readouterr().err
    assert main(["train", entry.name, "--seed", "-1", "--out", str(out)]) == 2
    assert "--seed" in capsys.readouterr().err


def test_an_interrupted_train_command_keeps_the_old_file(entry, tmp_path, capsys, monkeypatch):
    from snakelab.cli import main
    from snakelab.snn.io import TRAINED_FORMAT

    out = tmp_path / "net.npz"             # an old network file (the CLI overwrites only those)
    np.savez(out, meta=np.array(json.dumps({"format": TRAINED_FORMAT})))
    old = out.read_bytes()

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setitem(registry._ENTRIES, entry.name,
                        dataclasses.replace(entry, train=interrupted))
    assert main(["train", entry.name, "--steps", "5", "--out", str(out), "--no-progress"]) == 130
    err = capsys.readouterr().err
    assert "interrupted" in err and f"{out} is unchanged" in err and "Traceback" not in err
    assert out.read_bytes() == old
    fresh = tmp_path / "new.npz"
    assert main(["train", entry.name, "--steps", "5", "--out", str(fresh), "--no-progress"]) == 130
    assert f"{fresh} was not written" in capsys.readouterr().err and not fresh.exists()


def test_the_shipped_network_loads_frozen_with_its_provenance(entry):
    net, meta = entry.load_shipped()
    assert not net.plastic and entry.load_shipped(plastic=True)[0].plastic
    assert meta["command"].startswith(f"snakelab train {entry.name}")
    assert meta["steps"] == entry.train_steps
    assert np.all(np.isfinite(net.weights))
    assert np.ptp(np.asarray(net.weights)[np.asarray(net.weights) != 0]) > 50    # trained


def test_an_evaluation_is_reproducible_with_a_seed_and_leaves_the_network_alone(entry,
                                                                                task_probe):
    net = entry.load_shipped()[0]
    before = np.array(net.weights)
    a, b = task_probe[entry.name](net, 3), task_probe[entry.name](net, 3)
    assert a.size > 10
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(net.weights, before)


def _bad_values(hint):
    origin = typing.get_origin(hint)
    args = typing.get_args(hint)
    if hint is bool or hint == "bool":
        return ["yes"]
    if hint in (int, "int"):
        return [0.5, math.nan]
    if hint in (float, "float"):
        return [math.nan, math.inf, "1.0"]
    if origin is typing.Union or type(hint).__name__ == "UnionType":
        return [v for a in args if a is not type(None) for v in _bad_values(a)]
    return []


def test_bad_task_parameters_name_themselves(entry):
    """Every number and flag of the task's parameters refuses a NaN, an infinity, a string or
    a fractional count with an error that names the field."""
    cls = entry.resolve("params")
    hints = typing.get_type_hints(cls)
    checked = 0
    for f in dataclasses.fields(cls):
        for value in _bad_values(hints[f.name]):
            with pytest.raises((ValueError, TypeError), match=f.name):
                cls(**{f.name: value})
            checked += 1
    assert checked >= 8


def test_a_task_of_your_own_is_one_entry(tmp_path, capsys):
    """The README's example ("Adding a task of your own"), run as written there."""
    import re
    from pathlib import Path

    readme = (Path(__file__).parents[1] / "README.md").read_text()
    block = re.search(r"<!-- own-task -->\s*```python\n(.*?)```", readme, re.S)
    assert block, "README.md lacks the own-task example"
    code = block.group(1).replace("steps=2000", "steps=40")
    names = {}
    try:
        exec(compile(code, "README own-task example", "exec"), names)
        assert "tracking-zigzag" in registry.names()
        from snakelab.cli import main

        out = tmp_path / "zig.npz"
        assert main(["train", "tracking-zigzag", "--steps", "30", "--out", str(out),
                     "--no-progress"]) == 0
        net, meta = registry.load_network("tracking-zigzag", out)
        assert meta["task"] == "tracking-zigzag" and net.weights.shape == (64, 2)
    finally:
        if "tracking-zigzag" in registry.names():
            registry.unregister("tracking-zigzag")


def test_a_task_is_unregistered_by_its_alias_too():
    """Found by a probe: unregister("wall following") raised KeyError (get took the alias)."""
    own = dataclasses.replace(registry.get("wall-following"), name="my-maze",
                              aliases=("my maze",), shipped=None)
    registry.register(own)
    try:
        registry.unregister("my maze")
        assert "my-maze" not in registry.names()
    finally:
        if "my-maze" in registry.names():
            registry.unregister("my-maze")


def test_each_task_documents_the_same_headings(entry):
    """As Gymnasium's environments do: description, observation, command, reward, start,
    episode end, parameters, in that order, in the task module's docstring."""
    import sys

    doc = sys.modules[entry.resolve("task").__module__].__doc__
    at = [doc.find(h) for h in ("**Description.**", "**Observation.**", "**Command.**",
                                "**Reward", "**Start", "**Episode end", "**Parameters.**")]
    assert -1 not in at and at == sorted(at), at


def test_tasks_only_read_what_they_observe(entry):
    """observe, rewards and termination leave the task as they found it: two calls in a row
    give the same answers (bookkeeping is the before_step/after_observe hooks')."""
    from snakelab.tasks.runner import Environment

    task_cls = entry.resolve("task")
    net = entry.resolve("network")(0, plastic=False)
    stack = entry.resolve("stack")(net, learn=False) if entry.name != "avoidance" else \
        entry.resolve("stack")(registry.load_shipped("tracking")[0], net, learn_avoidance=False)
    env = Environment(task_cls(), stack, seed=0)
    obs = env.reset()
    for _ in range(5):
        obs, _ = env.step(obs)
    task, body = env.task, env.body
    state = json.dumps(getattr(task, "_stats", {}), default=str, sort_keys=True)
    twice = [(task.rewards(body, obs), task.termination(body, obs)) for _ in range(2)]
    assert json.dumps(getattr(task, "_stats", {}), default=str, sort_keys=True) == state
    r0, r1 = twice[0][0], twice[1][0]
    assert twice[0][1] == twice[1][1]
    assert all(np.array_equal(r0[k], r1[k]) for k in r0)


@pytest.mark.parametrize("argv, target", [
    (["reproduce", "--quick", "--only", "R1", "--no-progress"], "snakelab.reproduce.run_experiments"),
    (["sweep", "tracking", "--param", "gamma=4,8", "--no-progress"], "snakelab.sweep.run_sweep"),
])
def test_interrupted_reproduce_and_sweep_stop_cleanly(argv, target, tmp_path, capsys,
                                                     monkeypatch):
    from snakelab.cli import main

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    module, _, name = target.rpartition(".")
    monkeypatch.setattr(importlib.import_module(module), name, interrupted)
    out = tmp_path / "out"
    assert main([*argv, "--out", str(out)]) == 130
    err = capsys.readouterr().err
    assert "interrupted" in err and "dropped" in err and "Traceback" not in err
    assert not list(out.glob("*.json"))         # no report or table written


def test_a_bad_out_is_refused_before_training(tmp_path, capsys):
    from snakelab.cli import main

    assert main(["train", "tracking", "--out", str(tmp_path), "--no-progress"]) == 2
    assert "--out must be a file" in capsys.readouterr().err
    (tmp_path / "a file").write_text("not a folder")
    assert main(["train", "tracking", "--out", str(tmp_path / "a file" / "x.npz"),
                 "--no-progress"]) == 2
    assert "cannot write in" in capsys.readouterr().err
    # found by a probe: --out /etc/passwd trained for 25,000 steps and replaced the file
    notes = tmp_path / "notes.txt"
    notes.write_text("mine")
    assert main(["train", "tracking", "--out", str(notes), "--no-progress"]) == 2
    assert "must name an .npz file" in capsys.readouterr().err
    other = tmp_path / "data.npz"
    np.savez(other, x=np.zeros(3))
    assert main(["train", "tracking", "--out", str(other), "--no-progress"]) == 2
    assert "is not a network snakelab wrote; it is left alone" in capsys.readouterr().err
    assert notes.read_text() == "mine" and set(np.load(other).files) == {"x"}
    assert main(["train", "tracking", "--out", "", "--no-progress"]) == 2
    assert "--out must name an .npz file, got ''" in capsys.readouterr().err
    from snakelab.snn.io import load_trained

    with pytest.raises(ValueError, match="task must be a task name"):      # was an IndexError
        load_trained(other, task=())


def test_a_folder_or_a_text_file_is_a_clear_error_when_loading(tmp_path):
    with pytest.raises(FileNotFoundError, match="is a folder"):
        registry.load_network("tracking", tmp_path)
    (tmp_path / "junk.npz").write_text("hello")
    with pytest.raises(ValueError, match=r"not a readable snakelab trained-network file \(not a "
                                         r"NumPy file\)") as info:
        registry.load_network("tracking", tmp_path / "junk.npz")
    assert "pickle" not in str(info.value)


def test_an_out_folder_that_takes_no_file_is_refused_before_training(tmp_path, capsys,
                                                                      monkeypatch):
    """Found by trying unseen cases: as root, ``os.access`` says /proc is writable, so
    ``snakelab train tracking --out /proc/x.npz`` trained, then died in a traceback from
    ``tempfile``. The check now tries a file; a save that still fails is one clear line."""
    import tempfile

    from snakelab.cli import main

    real = tempfile.TemporaryFile

    def refuse(*args, dir=None, **kwargs):
        if dir is not None and str(tmp_path) in str(dir):
            raise FileNotFoundError(2, "No such file or directory")
        return real(*args, dir=dir, **kwargs)

    monkeypatch.setattr(tempfile, "TemporaryFile", refuse)
    assert main(["train", "tracking", "--out", str(tmp_path / "x.npz"), "--no-progress"]) == 2
    assert "cannot write in" in capsys.readouterr().err

    monkeypatch.setattr(tempfile, "TemporaryFile", real)
    entry = registry.get("tracking")

    def failing_save(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(type(entry), "save", failing_save)
    assert main(["train", "tracking", "--steps", "3", "--out", str(tmp_path / "x.npz"),
                 "--no-progress"]) == 1
    err = capsys.readouterr().err
    assert "cannot write the trained network" in err and "Traceback" not in err


def test_load_shipped_refuses_a_plastic_that_is_not_a_bool():
    from snakelab.tasks import load_shipped

    with pytest.raises(TypeError, match="plastic must be a bool, got 'no'"):
        load_shipped("tracking", plastic="no")


def test_save_network_refuses_a_network_of_another_kind_shape_or_a_bad_seed(tmp_path):
    # a coward network saved as 'tracking' loaded back as one and failed only in evaluation
    from snakelab.tasks import load_shipped, save_network

    with pytest.raises(TypeError, match="must be a RSTDPNetwork for the task 'tracking', got CowardNetwork"):
        save_network("tracking", tmp_path / "a.npz", load_shipped("avoidance")[0])
    with pytest.raises(ValueError, match=r"weights of shape \(40, 2\), got \(64, 2\)"):
        save_network("wall-following", tmp_path / "b.npz", load_shipped("tracking")[0])
    with pytest.raises(ValueError, match="seed"):
        save_network("tracking", tmp_path / "c.npz", load_shipped("tracking")[0], seed=-3)
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("name", ["a_b", "my--maze", "-maze", "maze-", "my/maze", "Maze", "",
                                  "maze ", "mäze"])
def test_a_task_name_is_what_its_message_says(name):
    """Found by a probe: the message asked for lower-case words joined by '-', but "a_b",
    "my--maze" or "my/maze" (a path in `snakelab train`'s output) were taken."""
    with pytest.raises(ValueError, match="name must be a lower-case word or words joined by '-'"):
        dataclasses.replace(registry.get("wall-following"), name=name)
    with pytest.raises(TypeError, match="aliases must be a tuple of non-empty str"):
        dataclasses.replace(registry.get("wall-following"), name="my-maze", aliases=("", ))
    dataclasses.replace(registry.get("wall-following"), name="my-maze-2")
