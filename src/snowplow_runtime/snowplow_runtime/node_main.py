"""The nodes' main(): spin until Ctrl-C or SIGTERM; a bad setting is one clear fatal line."""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import rclpy
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from snowplow_runtime.stop_signals import catch_stop_signals, stop_requested

N = TypeVar('N', bound=Node)

CONFIG_EXIT_CODE = 1
"""Exit code of a node that stops on a bad parameter, file or absent device."""


def run_node(
    make_node: Callable[[], N],
    name: str,
    errors: tuple[type[Exception], ...],
    args: list[str] | None = None,
    *,
    spin: Callable[[N], object] | None = None,
    cleanup: Callable[[N], None] = lambda node: None,
) -> None:
    """Initialise rclpy, create the node with `make_node` and `spin` it (by default
    `spin_until_signal()`: until SIGINT or SIGTERM) until it returns.

    rclpy's own signal handlers are not installed: their KeyboardInterrupt can land
    anywhere, inside rclpy too (a timer's task cut short while being created prints a
    traceback at exit), and they shut the context down before the node can publish on its
    way out. A `spin` of one's own must therefore end by itself.

    An exception of `errors` (a bad setting, an absent device) is logged as one fatal
    line under `name` and exits with CONFIG_EXIT_CODE, without a traceback; an exception
    raised once the context is shut down (a callback cut short) is the stop, not an
    error. `cleanup` runs on the node before it is destroyed, however the spin ended.
    A stop requested before (a signal while the node module was imported) ends the node
    before rclpy is initialised.
    """
    spin = spin or spin_until_signal()
    if stop_requested.is_set():
        return
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    try:
        node = make_node()
        spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except errors as error:
        rclpy.logging.get_logger(name).fatal(str(error))
        raise SystemExit(CONFIG_EXIT_CODE) from None
    except Exception:
        # a context shut down under a running callback makes it fail on its publisher:
        # that is the stop
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            cleanup(node)
            node.destroy_node()
        rclpy.try_shutdown()


def spin_until_signal(
    done: Callable[[N], bool] = lambda node: False,
    executor: Callable[[], Executor] = SingleThreadedExecutor,
) -> Callable[[N], None]:
    """A `spin` for run_node that ends on SIGINT or SIGTERM with the context still up.

    The signals only set `stop_requested` (they never interrupt a callback, a message being
    taken or rclpy's own bookkeeping), so the node can still publish on its way out. The
    spin also ends once `done(node)`.
    It wakes at least every 50 ms of wall time, whatever clock the node uses. `executor`
    makes the executor: rclpy's SingleThreadedExecutor by default; a node with many
    messages and little work per message may take `rclpy.experimental.EventsExecutor`
    (C++, it does not rebuild a wait set for every message: docs/benchmarks.md, treatment
    record).
    """
    catch_stop_signals()

    def spin(node: N) -> None:
        spinner = executor()
        spinner.add_node(node)
        try:
            while not stop_requested.is_set() and not done(node):
                spinner.spin_once(timeout_sec=0.05)
        finally:
            spinner.remove_node(node)
            spinner.shutdown()

    return spin
