"""railslosh: braking of a partially filled railway tank wagon with liquid slosh.

Python API mirroring the CLI::

    import railslosh
    sc = railslosh.load_scenario("examples/paper.toml", ["liquid.fill=0.3"])
    res = railslosh.simulate(sc)
    res.summary["stopping_distance_m"], res.timeseries["F_fx"]
"""

__version__ = "0.1.0"

from .scenario import Scenario, load_scenario  # noqa: E402
from .simulation import simulate  # noqa: E402

__all__ = ["Scenario", "load_scenario", "simulate", "__version__"]
