"""The paper's settings (Rouse and Daltorio, "Visualization of Stable Heteroclinic
Channel-Based Movement Primitives", IEEE RA-L 6, 2021): its preset paths, its script's cost and
learner, and the Fig. 4 table.

``dmp()`` and ``smp()`` make the paper's models (10 s of 0.01 s steps, ``alpha_y = 4``,
``beta_y = 1``), with the same interface as ``saddlepath.DMP`` and ``saddlepath.SMP``.
"""

from ._saddlepath import _paper

presets = _paper.presets
preset = _paper.preset
script_cost = _paper.script_cost
learn_reference = _paper.learn_reference
fig4_table = _paper.fig4_table
smp = _paper.smp


def dmp(n_dims=2, n_weights_per_dim=10):
    """The paper's DMP (eqs. 1-4) with the script's learner: 1000 steps of 0.01 s,
    ``alpha_y = 4``, ``beta_y = 1``, ``alpha_x = 0.5``, logarithmic kernels."""
    from ._saddlepath import DMP

    return DMP(
        n_dims,
        execution_time=10.0,
        dt=0.01,
        n_weights_per_dim=n_weights_per_dim,
        variant="paper",
        learner="forces",
    )


__all__ = [
    "presets",
    "preset",
    "script_cost",
    "learn_reference",
    "fig4_table",
    "dmp",
    "smp",
]
