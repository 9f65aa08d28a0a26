"""In-cab display node: a web page for the driver, served from the truck computer.

ROS glue only: the subscriptions feed `CabViewModel`, `CabServer` sends its snapshot to
the page over a WebSocket every `push_period_s`, and the page's buttons call the
controller's `~/set_mode` and `~/manual_blast`. `treatment/material` is shown when a
node publishes it (its type is taken from the graph).
"""

from __future__ import annotations

import asyncio
import importlib
import threading
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
)
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Temperature
from std_srvs.srv import Trigger

from applicator_control.cab_display.server import CabServer
from applicator_control.cab_display.view_model import CabViewModel, DisplayConfig, FleetHintView
from applicator_control.errors import ApplicatorControlError, ConfigurationError
from applicator_control.qos import DECISION_QOS, ESTIMATE_QOS, STATE_QOS
from friction_msgs.msg import (
    ApplicatorState,
    ControllerStatus,
    FrictionDecision,
    FrictionEstimate,
)
from friction_msgs.srv import SetMode
from snowplow_runtime.node_main import run_node

MATERIAL_TOPIC = '/treatment/material'
SERVICE_TIMEOUT_S = 2.0
REMEMBERED_PRESSES = 256


def _stamp(msg: Any) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _numbers(msg: Any) -> dict[str, float]:
    """The numbers of a totals message by name: its scalar numeric fields, and each list of
    names paired with the numeric list of the same length (MaterialTotals: `materials`
    with `placed`)."""
    scalars, names, lists = {}, [], []
    for field in msg.get_fields_and_field_types():
        value = getattr(msg, field)
        if isinstance(value, int | float) and not isinstance(value, bool):
            scalars[field] = float(value)
        elif isinstance(value, list) and value and all(isinstance(v, str) for v in value):
            names.append(value)
        elif hasattr(value, '__len__') and not isinstance(value, str | bytes | list):
            lists.append([float(v) for v in value])
    for labels in names:
        values = next((v for v in lists if len(v) == len(labels)), None)
        if values is not None:
            scalars.update(zip(labels, values, strict=True))
    return scalars


class CabDisplayNode(Node):
    """Subscribes to what the driver needs and serves it as a page."""

    def __init__(self) -> None:
        super().__init__('cab_display_node')
        d = self.declare_parameter
        d('host', '127.0.0.1', ParameterDescriptor(
            description='address to listen on (0.0.0.0: the cab tablet on the truck LAN)',
            read_only=True))
        d('port', 8080, ParameterDescriptor(description='TCP port of the page', read_only=True,
                                            integer_range=[IntegerRange(from_value=1,
                                                                        to_value=65535)]))
        for name, default, text, bounds in (
                ('push_period_s', 0.1, 's between updates sent to the page', (0.02, 0.2)),
                ('stale_s', 1.0, 's; older friction, decision, relay or controller data is '
                 'shown stale', (0.2, 10.0)),
                ('mu_red_below', 0.3, 'friction below this is red', (0.0, 1.0)),
                ('mu_yellow_below', 0.6, 'friction below this is yellow (report §3.2)',
                 (0.0, 1.0))):
            d(name, default, ParameterDescriptor(description=text, read_only=True,
                                                 floating_point_range=[FloatingPointRange(
                                                     from_value=bounds[0],
                                                     to_value=bounds[1])]))
        d('controller', 'controller_node', ParameterDescriptor(
            description='name of the controller node whose services the buttons call',
            read_only=True))
        p = self.get_parameter
        if p('mu_red_below').value > p('mu_yellow_below').value:
            raise ConfigurationError('mu_red_below must not exceed mu_yellow_below')
        self._lock = threading.Lock()
        self._model = CabViewModel(DisplayConfig(
            mu_red_below=p('mu_red_below').value, mu_yellow_below=p('mu_yellow_below').value,
            stale_s=p('stale_s').value))
        self._presses: dict[int, dict[str, Any]] = {}
        controller = p('controller').value
        self._set_mode = self.create_client(SetMode, f'/{controller}/set_mode')
        self._blast = self.create_client(Trigger, f'/{controller}/manual_blast')

        self.create_subscription(FrictionEstimate, 'friction/estimate', self._on_estimate,
                                 ESTIMATE_QOS)
        self.create_subscription(FrictionDecision, 'friction/decision', self._on_decision,
                                 DECISION_QOS)
        for which in ('pavement', 'air'):
            self.create_subscription(
                Temperature, f'roadwatch/{which}_temperature',
                lambda msg, w=which: self._on_temperature(w, msg),
                qos_profile_sensor_data)
        self.create_subscription(ApplicatorState, 'applicator/state', self._on_applicator,
                                 STATE_QOS)
        self.create_subscription(ControllerStatus, 'applicator/controller_status',
                                 self._on_controller, STATE_QOS)
        self.create_subscription(DiagnosticArray, '/diagnostics', self._on_diagnostics, 50)
        self._material_sub = None
        self.create_timer(1.0, self._find_material)

        self._server = CabServer(self._snapshot, self._on_press, p('host').value,
                                 p('port').value, p('push_period_s').value)
        try:
            self._server.start()
        except OSError as error:
            raise ConfigurationError(
                f'cannot serve the page on {p("host").value}:{p("port").value}: {error}'
            ) from None
        self.get_logger().info(
            f'cab display on http://{p("host").value}:{p("port").value}/')

    def close(self) -> None:
        self._server.stop()

    # --- inputs -----------------------------------------------------------------------
    def _update(self, method: Any, *args: Any) -> None:
        with self._lock:
            method(time.monotonic(), *args)

    def _on_estimate(self, msg: FrictionEstimate) -> None:
        if not len(msg.mu) or not msg.sample_rate > 0.0:
            return
        stamp = _stamp(msg) + (len(msg.mu) - 1) / msg.sample_rate
        speed = float(msg.speed[-1]) if len(msg.speed) else float('nan')
        with self._lock:
            self._model.on_estimate(time.monotonic(), float(msg.mu[-1]), bool(msg.valid[-1]),
                                    speed, stamp)

    def _on_temperature(self, which: str, msg: Temperature) -> None:
        with self._lock:
            self._model.on_temperature(which, time.monotonic(), msg.temperature)

    def _on_decision(self, msg: FrictionDecision) -> None:
        self._update(self._model.on_decision, msg.decision, msg.reason)

    def _on_applicator(self, msg: ApplicatorState) -> None:
        self._update(self._model.on_applicator, msg.applicator_on, msg.fault, msg.output)

    def _on_controller(self, msg: ControllerStatus) -> None:
        hint = FleetHintView(msg.fleet_hint_truck, msg.fleet_hint_age_s,
                             msg.fleet_hint_distance_m, msg.fleet_hint_active) \
            if msg.fleet_hint_truck else None
        self._update(self._model.on_controller, msg.mode, msg.would_apply, msg.command_on,
                     msg.reason, msg.blast_remaining_s, hint)

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        with self._lock:
            now = time.monotonic()
            for status in msg.status:
                level = status.level if isinstance(status.level, int) else \
                    int.from_bytes(status.level, 'little')
                self._model.on_diagnostic(now, status.name, level, status.message)

    def _find_material(self) -> None:
        """Subscribe to the treatment record's totals once a node offers them."""
        if self._material_sub is not None:
            return
        types = dict(self.get_topic_names_and_types()).get(MATERIAL_TOPIC)
        if not types:
            return
        package, _, name = types[0].split('/')
        try:
            msg_type = getattr(importlib.import_module(f'{package}.msg'), name)
        except (ImportError, AttributeError) as error:
            self.get_logger().warning(f'{MATERIAL_TOPIC} type {types[0]} unknown: {error}',
                                      throttle_duration_sec=60.0)
            return
        self._material_sub = self.create_subscription(
            msg_type, MATERIAL_TOPIC,
            lambda msg: self._update(self._model.on_material, _numbers(msg)), STATE_QOS)
        self.get_logger().info(f'showing material totals from {MATERIAL_TOPIC}')

    def _snapshot(self) -> dict[str, Any]:
        with self._lock:
            snap = self._model.snapshot(time.monotonic())
        snap['server_time'] = time.time()
        return snap

    # --- buttons ----------------------------------------------------------------------
    async def _on_press(self, press: dict[str, Any]) -> dict[str, Any]:
        """One button press from the page; a press id seen before gets its first answer."""
        press_id = int(press['id'])
        if press_id in self._presses:
            return self._presses[press_id]
        action = press['action']
        if action == 'mode':
            request = SetMode.Request(mode=str(press['mode']), request_id=press_id)
            answer = await self._call(self._set_mode, request)
        elif action == 'blast':
            answer = await self._call(self._blast, Trigger.Request())
        else:
            raise KeyError(f'unknown action {action!r}')
        reply = {'reply': press_id, **answer}
        if answer.get('answered'):
            self._presses[press_id] = reply
            while len(self._presses) > REMEMBERED_PRESSES:
                del self._presses[next(iter(self._presses))]
        self.get_logger().info(f'cab press {press_id} {action}: {answer["message"]}')
        return reply

    async def _call(self, client: Any, request: Any) -> dict[str, Any]:
        if not client.service_is_ready():
            return {'success': False, 'answered': False,
                    'message': f'the controller does not answer ({client.srv_name})'}
        loop = self._server.loop
        done: asyncio.Future = loop.create_future()
        future = client.call_async(request)
        future.add_done_callback(
            lambda f: loop.call_soon_threadsafe(
                lambda: done.done() or done.set_result(f.result())))
        try:
            response = await asyncio.wait_for(done, SERVICE_TIMEOUT_S)
        except TimeoutError:
            return {'success': False, 'answered': False,
                    'message': f'no answer from the controller in {SERVICE_TIMEOUT_S} s'}
        return {'success': response.success, 'answered': True, 'message': response.message}


def main(args: list[str] | None = None) -> None:
    run_node(CabDisplayNode, 'cab_display_node', (ApplicatorControlError,), args,
             cleanup=CabDisplayNode.close)


if __name__ == '__main__':
    main()
