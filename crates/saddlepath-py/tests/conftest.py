import numpy as np
import pytest


@pytest.fixture
def demo():
    """A 1000-sample 2-D demonstration over 1 s that starts and ends at rest."""
    T = np.linspace(0.0, 1.0, 1000)
    Y = np.column_stack([0.5 * np.cos(2.0 * np.pi * T), np.sin(np.pi * T) ** 2])
    return T, Y


def largest_error(T, Y, T2, Y2):
    """The largest distance, per coordinate, of a rollout from the demonstration at its samples."""
    return max(
        np.max(np.abs(Y2[:, d] - np.interp(T2, T, Y[:, d]))) for d in range(Y.shape[1])
    )
