"""Deprecated: the head sensors moved into one module each (snakelab 0.2.0).

- ``cast_rays``, ``ray_segment_hits``, ``ray_circle_hits`` → :mod:`snakelab.sim2d.rays`;
- ``Camera``, ``CameraParams``, ``luminance``, ``red_mask`` → :mod:`snakelab.sim2d.camera`;
- ``ProximitySensors`` → :mod:`snakelab.sim2d.proximity`, and ``ProximityParams`` is now
  ``ProximitySensorParams`` there;
- ``DVS``, ``dvs_events`` → :mod:`snakelab.sim2d.dvs`, and ``DVSParams`` is now
  ``DVSSensorParams`` there;
- ``EventAccumulator`` → :mod:`snakelab.coding.encoders` (condensing event frames is encoding).

Every old name still imports from here, with a ``DeprecationWarning``; this module goes away in
the next release. The public names are also importable from :mod:`snakelab.sim2d`.
"""

from snakelab._compat import moved

__getattr__ = moved(__name__, {
    "cast_rays": "snakelab.sim2d.rays",
    "ray_segment_hits": "snakelab.sim2d.rays",
    "ray_circle_hits": "snakelab.sim2d.rays",
    "Camera": "snakelab.sim2d.camera",
    "CameraParams": "snakelab.sim2d.camera",
    "SKY_COLOR": "snakelab.sim2d.camera",
    "FLOOR_COLORS": "snakelab.sim2d.camera",
    "luminance": "snakelab.sim2d.camera",
    "red_mask": "snakelab.sim2d.camera",
    "ProximitySensors": "snakelab.sim2d.proximity",
    "ProximityParams": "snakelab.sim2d.proximity:ProximitySensorParams",
    "DVS": "snakelab.sim2d.dvs",
    "dvs_events": "snakelab.sim2d.dvs",
    "DVSParams": "snakelab.sim2d.dvs:DVSSensorParams",
    "EventAccumulator": "snakelab.coding.encoders",
})
