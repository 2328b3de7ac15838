from . import paper as paper
from ._saddlepath import DMP as DMP, Network as Network, SMP as SMP, __version__ as __version__
