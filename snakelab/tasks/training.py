"""The one training loop of every task (thesis §6.3.5, §6.4.1, §6.5.5).

A training runs episodes of an :class:`~snakelab.tasks.runner.Environment` until a budget of
control steps is spent. Within an episode each pathway's network learns from the reward its
task gives at every control step (:meth:`~snakelab.tasks.runner.Task.rewards`, handed over by
the stack). After an episode, the rewards the episode earned as a whole
(:meth:`~snakelab.tasks.runner.Task.episode_rewards`: Algorithm 2's terminal reward of the
avoidance task) are delivered to their pathways' networks (``network.deliver(reward)``).

Units: control steps (50 ms in the thesis, Table A.2).
"""

from __future__ import annotations

from typing import Callable

from snakelab import _validate as check
from snakelab.tasks.record import TaskRecord

__all__ = ["train"]


def deliver_episode_rewards(env, record: TaskRecord) -> dict:
    """Deliver the task's :meth:`~snakelab.tasks.runner.Task.episode_rewards` for ``record``
    to the networks of the pathways that learn; returns what was delivered."""
    rewards = env.task.episode_rewards(record)
    for name, reward in rewards.items():
        pathway = env.stack.pathways.get(name)
        if pathway is None:
            raise KeyError(f"the task rewards a pathway {name!r} that the stack does not have "
                           f"(it has {sorted(env.stack.pathways)})")
        if pathway.learn:
            pathway.network.deliver(reward)
    return rewards


def train(env, steps: int, *, progress: bool = False, desc: str = "training",
          summary: Callable[[TaskRecord], dict] | None = None,
          until: Callable[[list[TaskRecord]], bool] | None = None,
          after_episode: Callable[[TaskRecord], None] | None = None) -> list[TaskRecord]:
    """Run episodes of ``env`` until ``steps`` control steps have passed in all (the last
    episode is cut at the budget); the stack learns as its pathways say (``Pathway.learn``),
    and each episode's :meth:`~snakelab.tasks.runner.Task.episode_rewards` are delivered after
    it.

    Args:
        env: the environment (its task ends each episode).
        steps: the budget of control steps, ≥ 1.
        progress: a tqdm bar over the steps, with ``summary(record)`` of the last episode.
        desc: the bar's label.
        summary: a few numbers of an episode for the bar (e.g. its mean |d|).
        until: stop early once ``until(records)`` is true (checked after every episode).
        after_episode: called with each episode's record once its rewards are delivered (e.g.
            to keep the weights after every episode).

    Returns:
        The records of every episode, in order (record as ``env``'s options say: switch them
        off for speed).
    """
    steps = check.integer("steps", steps, lo=1)
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=steps, desc=desc, unit="step", leave=False)
    done, records = 0, []
    try:
        while done < steps:
            rec = env.run(steps=steps - done)
            deliver_episode_rewards(env, rec)
            if after_episode is not None:
                after_episode(rec)
            done += max(rec.steps, 1)
            records.append(rec)
            if bar is not None:
                bar.update(min(max(rec.steps, 1), bar.total - bar.n))
                info = {"episodes": len(records)}
                if summary is not None:
                    info.update(summary(rec))
                bar.set_postfix(info)
            if until is not None and until(records):
                break
    finally:
        if bar is not None:
            bar.close()
    return records
