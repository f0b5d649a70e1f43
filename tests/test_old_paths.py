"""The 0.1 import paths are gone in 0.2.0, and each one's replacement (CHANGELOG, "Removed")
imports."""

from __future__ import annotations

import importlib

import pytest

#: Whole modules that were deprecation shims → where their names live now.
REMOVED_MODULES = {
    "snakelab.widgets_cpg": "snakelab.widgets.cpg",
    "snakelab.widgets_snn": "snakelab.widgets.snn",
    "snakelab.widgets_sensors": "snakelab.widgets.sensors",
    "snakelab.widgets_3d": "snakelab.widgets.sim3d",
    "snakelab.sim2d.sensors": "snakelab.sim2d.camera",
    "snakelab._compat": "snakelab._floors",
    # the task house (issue 21): the sweep is an app, the task figures on the drawing floor
    "snakelab.tasks.sweep": "snakelab.sweep",
    "snakelab.tasks.plots": "snakelab.figures",
}

_TRACKS = ("PolylinePath", "SinePath", "double_sine", "ladder_path", "training_sine",
           "zigzag_path")
_SCENES = ("obstacle_training", "target_training", "tracking_arena", "two_rooms")

#: Old "module:name" → new "module:name".
REMOVED_NAMES = {
    **{f"snakelab.sim2d:{n}": f"snakelab.tasks:{n}" for n in _TRACKS + _SCENES},
    **{f"snakelab.sim2d.world:{n}": f"snakelab.tasks.tracks:{n}" for n in _TRACKS},
    **{f"snakelab.sim2d.scenes:{n}": f"snakelab.tasks.scenes:{n}" for n in _SCENES},
    "snakelab.sim2d:ProximityParams": "snakelab.sim2d:ProximitySensorParams",
    "snakelab.sim2d:DVSParams": "snakelab.sim2d:DVSSensorParams",
    "snakelab.sim2d:EventAccumulator": "snakelab.coding:EventAccumulator",
    **{f"{m}:ProximityParams": f"{m}:ProximityEncoderParams"
       for m in ("snakelab.coding", "snakelab.coding.encoders")},
    **{f"{m}:DVSParams": f"{m}:DVSEncoderParams"
       for m in ("snakelab.coding", "snakelab.coding.encoders")},
    "snakelab.coding:dvs_events": "snakelab.sim2d:dvs_events",
    "snakelab.coding.encoders:dvs_events": "snakelab.sim2d.dvs:dvs_events",
    "snakelab.sim3d:Gait3DController": "snakelab.control:Gait3DController",
    "snakelab.sim3d:LocomotionSpeeds": "snakelab.analysis:LocomotionSpeeds",
    "snakelab.sim3d:locomotion_speeds": "snakelab.analysis:locomotion_speeds",
    "snakelab.widgets:simulate": "snakelab.tasks:run_gait",
    "snakelab.widgets:measured_radius": "snakelab.analysis:turning_circle",
    "snakelab.reproduce.gait_experiments:run_gait": "snakelab.tasks:run_gait",
    "snakelab.reproduce.gait_experiments:head_yaw_amplitude": "snakelab.tasks:head_yaw_amplitude",
    "snakelab.reproduce.cpg_experiments:R6_BASE": "snakelab.tasks:SWITCH_BASE_GAIT",
    "snakelab.reproduce.cpg_experiments:R7_BASE": "snakelab.tasks:PLANAR_TRANSITION_GAIT",
    "snakelab.reproduce.cpg_experiments:R7_SNAKE": "snakelab.tasks:PLANAR_TRANSITION_SNAKE",
    "snakelab.reproduce.cpg_experiments:r7_transitions": "snakelab.tasks:planar_transitions",
    **{f"snakelab.reproduce.cpg_experiments:{n}": f"snakelab.tasks:{n}"
       for n in ("setpoints", "switched_run", "new_steady_ratio", "startup_scan")},
    "snakelab.reproduce.cpg_experiments:torque_ratio": "snakelab.analysis:transition_torque_ratio",
    **{f"snakelab.reproduce.sim3d_experiments:R7B_{n}": f"snakelab.tasks:TRANSITION_3D_{n}"
       for n in ("AMPLITUDE", "FREQUENCY", "PERIOD", "GAITS")},
    "snakelab.reproduce.sim3d_experiments:r7b_cases": "snakelab.tasks:transitions_3d",
    **{f"snakelab.reproduce.sim3d_experiments:{n}": f"snakelab.tasks:{n}"
       for n in ("switch_times", "switched_run_3d")},
    "snakelab.reproduce.sim3d_experiments:transition_torque_ratio":
        "snakelab.analysis:transition_torque_ratio",
    # the task house (issue 21): one save/load layer, the shipped networks in snakelab.data,
    # read through the task registry
    **{f"snakelab.tasks.tracking:{n}": f"snakelab.snn.io:{n}"
       for n in ("save_trained", "read_trained", "load_trained", "TRAINED_VERSION")},
    "snakelab.tasks.tracking:load_shipped": "snakelab.tasks:load_shipped",
    "snakelab.tasks.tracking:SHIPPED_NETWORK": "snakelab.tasks.registry:TaskEntry",
    "snakelab.tasks.avoidance:SHIPPED_AVOIDANCE": "snakelab.tasks.registry:TaskEntry",
    "snakelab.tasks.wall_following:SHIPPED_WALL_FOLLOWING": "snakelab.tasks.registry:TaskEntry",
    **{f"snakelab.tasks:{n}": "snakelab.tasks:load_network"
       for n in ("load_avoidance", "load_wall_following")},
    **{f"snakelab.tasks:{n}": "snakelab.tasks:save_network"
       for n in ("save_avoidance", "save_wall_following")},
    "snakelab.tasks:load_shipped_avoidance": "snakelab.tasks:shipped_pair",
    "snakelab.tasks:load_shipped_wall_following": "snakelab.tasks:load_shipped",
    "snakelab.tasks:SHIPPED_AVOIDANCE": "snakelab.tasks.registry:TaskEntry",
    "snakelab.tasks:SHIPPED_WALL_FOLLOWING": "snakelab.tasks.registry:TaskEntry",
    "snakelab.tasks:EventRateEncoder": "snakelab.coding:EventRateEncoder",
    "snakelab.tasks.avoidance:run_training": "snakelab.tasks:train",
    "snakelab.tasks.runner:train": "snakelab.tasks.training:train",
    "snakelab.tasks.wall_following:TASK": "snakelab.tasks.wall_following:PATHWAY",
    **{f"snakelab.snn.network:{n}": f"snakelab.snn.io:{n}"
       for n in ("STATE_VERSION", "write_state_file", "read_state_file", "strip_prefix")},
    **{f"snakelab.snn.io:{n}": "snakelab.snn.io:load_network" for n in ("load_rstdp", "load_hidden")},
}


@pytest.mark.parametrize("old, new", sorted(REMOVED_MODULES.items()))
def test_a_removed_module_does_not_import_and_its_replacement_does(old, new):
    with pytest.raises(ModuleNotFoundError, match=old.rpartition(".")[2]):
        importlib.import_module(old)
    importlib.import_module(new)


@pytest.mark.parametrize("old, new", sorted(REMOVED_NAMES.items()))
def test_a_removed_name_does_not_import_and_its_replacement_does(old, new):
    module, _, name = old.partition(":")
    with pytest.raises(ImportError, match=name):
        exec(f"from {module} import {name}", {})
    with pytest.raises(AttributeError, match=name):
        getattr(importlib.import_module(module), name)
    new_module, _, new_name = new.partition(":")
    getattr(importlib.import_module(new_module), new_name)
