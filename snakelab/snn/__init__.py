"""Spiking layer of the controller (thesis ch. 5), identical to NEST.

Units: ms, mV, pA, pF, Hz (NEST's), unlike the rest of snakelab.

- :mod:`~snakelab.snn.params` — :class:`LIFParams` (Table A.2), :class:`RSTDPParams`;
- :mod:`~snakelab.snn.lif` — exact grid integration of ``iaf_psc_alpha``, the alpha PSC,
  the f–I curve (analytic and on the grid), the free membrane's charging curve and a
  forward-Euler PSP for comparison;
- :mod:`~snakelab.snn.inputs` — Poisson/parrot input trains, spike-time conversions;
- :mod:`~snakelab.snn.stdp` — STDP window, eligibility trace and the closed forms of the
  R-STDP rule;
- :mod:`~snakelab.snn.network` — :class:`RSTDPNetwork`, inputs → LIF with R-STDP,
  ``step(rates, reward) -> spike counts`` per 50 ms control step;
- :mod:`~snakelab.snn.state` — :class:`NetworkState`, the network's state as named arrays;
- :mod:`~snakelab.snn.io` — saving and loading every network (versioned ``.npz``, the full
  state or a trained network's weights with its provenance); each kind registers with it;
- :mod:`~snakelab.snn.hidden` — :class:`HiddenRSTDPNetwork`, the same with a hidden LIF layer
  (fixed or R-STDP input → hidden synapses);
- :mod:`~snakelab.snn.masked` — :class:`MaskedRSTDPNetwork`, outputs that hear only some inputs
  (the coward wiring of §6.4.4.2);
- :mod:`~snakelab.snn.probes` — the STDP window and the Fig. 5.3 run measured on one synapse;
- :mod:`~snakelab.snn.nest_backend` — the same network run by NEST (optional).
"""

from snakelab.snn.hidden import HiddenRSTDPNetwork
from snakelab.snn.inputs import counts_to_times, poisson_counts, poisson_events, spike_times_to_counts
from snakelab.snn.io import (STATE_VERSION, load_network, load_trained, read_trained, save_network,
                             save_trained)
from snakelab.snn.lif import (FICurve, LIFResponse, LIFState, Propagators, alpha_psc, euler_psp,
                              fi_curve, lif_rate, lif_response, membrane_charging, rheobase,
                              simulate_lif)
from snakelab.snn.masked import MaskedRSTDPNetwork
from snakelab.snn.network import RSTDPNetwork
from snakelab.snn.params import LIFParams, RSTDPParams
from snakelab.snn.probes import RSTDPRun, measured_window, rstdp_run
from snakelab.snn.state import NetworkState
from snakelab.snn.stdp import eligibility_trace, stdp_window, weight_change_hold, weight_change_write

__all__ = [
    "LIFParams", "RSTDPParams", "LIFState", "Propagators", "simulate_lif", "lif_rate",
    "poisson_counts", "poisson_events", "spike_times_to_counts", "counts_to_times", "RSTDPNetwork",
    "HiddenRSTDPNetwork", "MaskedRSTDPNetwork", "NetworkState", "STATE_VERSION", "save_network",
    "load_network", "save_trained", "load_trained", "read_trained",
    "stdp_window", "weight_change_write", "weight_change_hold", "eligibility_trace",
    "alpha_psc", "rheobase", "fi_curve", "FICurve", "lif_response", "LIFResponse",
    "measured_window", "rstdp_run", "RSTDPRun", "membrane_charging", "euler_psp",
]
