"""respawn: crashes are restarted with a growing delay, configuration errors never."""

import signal

from snowplow_runtime.node_main import CONFIG_EXIT_CODE
from snowplow_runtime.respawn import FIRST_DELAY_S, MAX_DELAY_S, respawn_delay_s


def test_a_configuration_error_or_a_clean_stop_is_not_restarted():
    for restarts in (0, 3):
        assert respawn_delay_s(CONFIG_EXIT_CODE, restarts) is None
        assert respawn_delay_s(0, restarts) is None


def test_a_crash_is_restarted_with_a_doubling_delay_up_to_the_limit():
    delays = [respawn_delay_s(-signal.SIGKILL, restarts) for restarts in range(8)]
    assert delays[:4] == [FIRST_DELAY_S, 2 * FIRST_DELAY_S, 4 * FIRST_DELAY_S, 8 * FIRST_DELAY_S]
    assert delays[-1] == MAX_DELAY_S
    assert delays == sorted(delays)
    assert respawn_delay_s(2, 0) == FIRST_DELAY_S  # an uncaught exception
