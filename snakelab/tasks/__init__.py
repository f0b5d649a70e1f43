"""Tasks: closed-loop runs of the whole controller hierarchy (thesis ch. 6, Fig. 6.1).

The floor between :mod:`snakelab.control` and the apps. A task is a world + robot + sensors +
controller stack + reward + termination + metrics, stepped at the control period over the
physics step.
"""

__all__: list[str] = []
