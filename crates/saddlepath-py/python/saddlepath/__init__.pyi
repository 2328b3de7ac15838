from . import paper as paper
from ._saddlepath import DMP as DMP, SMP as SMP, __version__ as __version__
