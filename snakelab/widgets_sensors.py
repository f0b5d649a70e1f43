"""Deprecated (snakelab 0.2.0): the chapter 8 figures moved to :mod:`snakelab.widgets.sensors`.

Every name still answers here, with a ``DeprecationWarning`` that names its new home; this
module goes away in the next release.
"""

from snakelab._compat import moved

__getattr__ = moved(__name__, {name: "snakelab.widgets.sensors" for name in (
    "SCENES", "CONTROL_STEP", "CameraGeometryDemo", "CameraView", "DVSEncoderDemo",
    "DVSTurnDemo", "DecoderDemo", "ImageEncoderDemo", "ProximityEncodingDemo", "ProximitySweep",
    "SensorDemo", "SensorRun", "camera_geometry_demo", "camera_view", "decoder_demo",
    "drive", "dvs_encoder_demo", "dvs_turn_demo", "frame_pair", "image_encoder_demo",
    "make_scene", "proximity_encoding_demo", "proximity_sweep", "scene_view", "sensor_demo",
    "wall_edge_rows",)})
