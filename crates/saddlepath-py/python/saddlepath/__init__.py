"""Saddlepath: Dynamic Movement Primitives and SHC-based Movement Primitives.

The classes follow movement_primitives' interface, so that code written for it runs by changing
the import::

    import numpy as np
    from saddlepath import DMP

    T = np.linspace(0.0, 1.0, 101)
    Y = np.column_stack([np.cos(np.pi * T), np.sin(np.pi * T)])
    dmp = DMP(n_dims=2, execution_time=1.0, dt=0.01, n_weights_per_dim=10)
    dmp.imitate(T, Y)
    dmp.configure(start_y=Y[0], goal_y=[0.0, 0.5])
    T2, Y2 = dmp.open_loop()

``DMP`` is movement_primitives' DMP by default (``variant="paper"`` for the paper's);
``SMP`` is an SHC-based Movement Primitive with designed dwell times, holds and the step API;
``Network`` is a branching SMP, learned from one demonstration per route and decided by a bias;
``saddlepath.paper`` has the paper's presets, cost and Fig. 4 table.
"""

from ._saddlepath import DMP, SMP, Network, __version__
from . import paper

__all__ = ["DMP", "SMP", "Network", "paper", "__version__"]
