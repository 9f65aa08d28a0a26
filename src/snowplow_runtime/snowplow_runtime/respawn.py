"""Which ended node the launch file starts again, and after how long.

A crash (any other exit code, or a signal) is restarted after a delay that doubles with
each restart, from FIRST_DELAY_S up to MAX_DELAY_S. A clean stop (0) and a configuration
error (CONFIG_EXIT_CODE: a bad parameter or an absent device, said in the node's FATAL line)
are not: starting the node again would only repeat them.
"""

from snowplow_runtime.node_main import CONFIG_EXIT_CODE

FIRST_DELAY_S = 2.0
MAX_DELAY_S = 60.0


def respawn_delay_s(returncode: int, restarts: int) -> float | None:
    """Seconds to wait before starting a node again that ended with ``returncode`` after
    ``restarts`` earlier restarts; None: leave it stopped."""
    if returncode in (0, CONFIG_EXIT_CODE):
        return None
    return min(FIRST_DELAY_S * 2.0 ** restarts, MAX_DELAY_S)
