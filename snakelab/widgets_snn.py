"""Deprecated (snakelab 0.2.0): the chapter 6–7 figures moved to :mod:`snakelab.widgets.snn`,
their maths to :mod:`snakelab.snn`.

Every name still answers here, with a ``DeprecationWarning`` that names its new home; this
module goes away in the next release.
"""

from snakelab._compat import moved

__getattr__ = moved(__name__, {
    **{name: "snakelab.widgets.snn" for name in (
    "DT", "LIFDemo", "lif_demo", "FIDemo", "fi_demo",
    "STDPDemo", "stdp_demo", "RSTDPDemo", "rstdp_demo", "ProximityDemo",
    "proximity_demo")},
    "alpha_psc": "snakelab.snn.lif",
    "fi_curve": "snakelab.snn.lif",
    "FICurve": "snakelab.snn.lif",
    "eligibility_trace": "snakelab.snn.stdp",
    "measured_window": "snakelab.snn.probes",
    "rstdp_run": "snakelab.snn.probes",
    "FIG53_PRE": "snakelab.snn.probes",
    "FIG53_POST_DRIVE": "snakelab.snn.probes",
})
